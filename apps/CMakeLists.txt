file(GLOB SEMAP_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(semap ${SEMAP_APP_SOURCES})
target_link_libraries(semap PRIVATE semap::all Boost::program_options nlohmann_json::nlohmann_json)
target_compile_options(semap PRIVATE -Wall -Wextra)
