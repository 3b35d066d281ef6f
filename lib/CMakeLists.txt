# semap's library: one folder and one static library per subsystem, each a set
# of header/source pairs (lib/semap/<subsystem>/<concept>.hpp + .cpp, included
# as "semap/<subsystem>/<concept>.hpp"). Targets link in one direction only:
#
#   base          errors, text and file checks, chunked arrays, async stages
#   io            camera, sequences, trajectories, labels, detections, PCD/PLY, object records, atomic outputs
#   registration  depth filtering, projective ICP, features, local model, pose graph, the frame tracker
#   mapping       voxel map, labeling methods (hysteresis, posts), the pipeline, result files
#   objects       dominant planes, geometric segments, label refinement, object instances
#   grid          the 2D occupancy-grid variant of posts
#   network       classifiers and detectors run with OpenCV dnn, model presets
#   eval          semantic, trajectory and object-instance evaluation
#   synth         synthetic scenes, rendering and recordings (tests and benchmarks)
#   plots         pictures: profile.png, topdown.png, point-cloud views, legends and scale bars
#   batch         manifests of many runs, child processes, the summary table of their results
#
#   base <- io <- registration <- mapping <- grid;  io <- plots <- mapping;  mapping <- objects;  io <- network;  io <- eval;  io <- synth;  eval <- batch

# -fno-trapping-math: semap never reads floating-point exception flags, and
# without it GCC will not vectorise loops with float compares and selects
# (depth conversion, halving: 10-25x slower). -fno-math-errno: semap never
# reads errno after a maths function, and with it a sqrt keeps a loop scalar
# (the projective linearisation). Results are unchanged: no reassociation, no
# fast-math.
set(SEMAP_LIB_ROOT ${CMAKE_CURRENT_SOURCE_DIR})

# semap_subsystem(NAME PUBLIC deps... PRIVATE deps...): the library semap_NAME
# (alias semap::NAME) from the .cpp files of lib/semap/NAME.
function(semap_subsystem name)
  cmake_parse_arguments(ARG "" "" "PUBLIC;PRIVATE" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${SEMAP_LIB_ROOT}/semap/${name}/*.cpp)
  add_library(semap_${name} STATIC ${sources})
  add_library(semap::${name} ALIAS semap_${name})
  target_include_directories(semap_${name} PUBLIC ${SEMAP_LIB_ROOT})
  target_compile_options(semap_${name} PRIVATE -Wall -Wextra -fno-trapping-math -fno-math-errno)
  target_link_libraries(semap_${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
endfunction()

semap_subsystem(base PUBLIC Threads::Threads)
target_compile_definitions(semap_base PUBLIC SEMAP_VERSION="${PROJECT_VERSION}")
semap_subsystem(io
  PUBLIC semap::base Eigen3::Eigen opencv_core pcl_common
  PRIVATE opencv_imgproc PkgConfig::spng PkgConfig::turbojpeg ZLIB::ZLIB nlohmann_json::nlohmann_json)
# pcl_common's interface does not carry PCL's include dirs on Debian; add them
# to the target (not globally).
target_include_directories(semap_io SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})
target_compile_definitions(semap_io PUBLIC ${PCL_DEFINITIONS})
semap_subsystem(registration
  PUBLIC semap::io
  PRIVATE opencv_imgproc opencv_features2d opencv_video Ceres::ceres
          pcl_kdtree pcl_search pcl_registration pcl_features pcl_filters)
semap_subsystem(plots
  PUBLIC semap::io
  PRIVATE opencv_imgproc)
semap_subsystem(mapping
  PUBLIC semap::registration semap::plots nlohmann_json::nlohmann_json
  PRIVATE pcl_kdtree)
semap_subsystem(objects
  PUBLIC semap::mapping
  PRIVATE pcl_sample_consensus)
semap_subsystem(grid
  PUBLIC semap::mapping
  PRIVATE opencv_imgproc)
semap_subsystem(network
  PUBLIC semap::io opencv_dnn)
# The presets (data/presets/*.ini) and class lists (data/labels/*.txt) are
# compiled in (network/bundled.hpp); editing one re-runs CMake.
file(GLOB SEMAP_BUNDLED_PRESETS ${PROJECT_SOURCE_DIR}/data/presets/*.ini)
file(GLOB SEMAP_BUNDLED_LABELS ${PROJECT_SOURCE_DIR}/data/labels/*.txt)
set(SEMAP_BUNDLED_ENTRIES "")
foreach(kind_file IN LISTS SEMAP_BUNDLED_PRESETS SEMAP_BUNDLED_LABELS)
  get_filename_component(kind_dir ${kind_file} DIRECTORY)
  get_filename_component(kind ${kind_dir} NAME)
  get_filename_component(name ${kind_file} NAME_WLE)
  file(READ ${kind_file} text)
  string(APPEND SEMAP_BUNDLED_ENTRIES "    {\"${kind}\", \"${name}\", R\"semap_bundle(${text})semap_bundle\"},\n")
endforeach()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${SEMAP_BUNDLED_PRESETS} ${SEMAP_BUNDLED_LABELS})
configure_file(${SEMAP_LIB_ROOT}/semap/network/bundled_data.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/bundled_data.cpp @ONLY)
target_sources(semap_network PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/bundled_data.cpp)
semap_subsystem(eval PUBLIC semap::io)
semap_subsystem(synth
  PUBLIC semap::io)
semap_subsystem(batch
  PUBLIC semap::eval
  PRIVATE nlohmann_json::nlohmann_json)

# Everything an application links: every subsystem.
add_library(semap_all INTERFACE)
add_library(semap::all ALIAS semap_all)
target_link_libraries(semap_all INTERFACE semap::grid semap::objects semap::network semap::eval semap::synth semap::batch)
