# Benchmark programs: they print figures and the command that produced them.
# They are not tests and are not registered with CTest.
file(GLOB SEMAP_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${SEMAP_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE semap::all opencv_imgcodecs opencv_imgproc pcl_kdtree pcl_search pcl_octree pcl_registration pcl_io nlohmann_json::nlohmann_json)
endforeach()
