# The semap core library. Sources are globbed so that each concept is one
# header/source pair: lib/include/semap/<concept>.hpp + lib/src/<concept>.cpp.
file(GLOB SEMAP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(semap_core STATIC ${SEMAP_SOURCES})
add_library(semap::core ALIAS semap_core)
target_include_directories(semap_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# -fno-trapping-math: semap never reads floating-point exception flags, and
# without it GCC will not vectorise loops with float compares and selects
# (depth conversion, halving: 10-25x slower). -fno-math-errno: semap never
# reads errno after a maths function, and with it a sqrt keeps a loop scalar
# (the projective linearisation). Results are unchanged: no reassociation, no
# fast-math.
target_compile_options(semap_core PRIVATE -Wall -Wextra -fno-trapping-math -fno-math-errno)
target_compile_definitions(semap_core PUBLIC SEMAP_VERSION="${PROJECT_VERSION}")
# Public headers need Eigen, OpenCV core and pcl/point_types.h only; the heavy
# PCL components (io, registration, kdtree) are private to the sources.
target_link_libraries(semap_core
  PUBLIC Eigen3::Eigen opencv_core pcl_common
  PRIVATE opencv_imgproc opencv_imgcodecs pcl_kdtree pcl_search pcl_octree
          pcl_registration pcl_features pcl_filters
          nlohmann_json::nlohmann_json Threads::Threads ZLIB::ZLIB)
# pcl_common's interface does not carry PCL's include dirs on Debian; add them
# to the target (not globally).
target_include_directories(semap_core SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})
target_compile_definitions(semap_core PUBLIC ${PCL_DEFINITIONS})
