find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable for the whole suite keeps link time low on 2 cores.
file(GLOB SEMAP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(semap_tests ${SEMAP_TEST_SOURCES})
target_link_libraries(semap_tests PRIVATE semap::all GTest::gtest_main opencv_imgcodecs opencv_imgproc pcl_io nlohmann_json::nlohmann_json)
target_compile_definitions(semap_tests PRIVATE
  SEMAP_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
  SEMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  SEMAP_BINARY="$<TARGET_FILE:semap>")
add_dependencies(semap_tests semap)
# OpenCV is not to load an OpenCL runtime in the tests either (semap's main
# says so for the CLI): the library's image calls run on the CPU.
gtest_discover_tests(semap_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600
                     ENVIRONMENT "OPENCV_OPENCL_RUNTIME=disabled")

if(SEMAP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
