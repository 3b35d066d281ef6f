# libFuzzer targets, one per parser of outside input (SEMAP_FUZZ=ON, clang).
# The library and apps are instrumented by the top-level options; each target
# links libFuzzer's main. Run them with scripts/fuzz.sh.
add_library(semap_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(semap_fuzz_support PUBLIC semap::all PRIVATE opencv_imgcodecs)

# The subcommands without main.cpp, for the --config target.
file(GLOB SEMAP_FUZZ_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/*.cpp)
list(FILTER SEMAP_FUZZ_CLI_SOURCES EXCLUDE REGEX "/main\\.cpp$")
add_library(semap_fuzz_cli STATIC ${SEMAP_FUZZ_CLI_SOURCES})
target_link_libraries(semap_fuzz_cli PUBLIC semap::all Boost::program_options PRIVATE nlohmann_json::nlohmann_json)

set(SEMAP_FUZZ_TARGETS list_file trajectory camera labels detections seven_scenes redwood config pcd ply
    posts_csv beam_ends_csv classes preset network_classes image)
foreach(name IN LISTS SEMAP_FUZZ_TARGETS)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE semap_fuzz_support)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_config PRIVATE semap_fuzz_cli)
