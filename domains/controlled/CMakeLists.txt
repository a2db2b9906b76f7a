# mmt::controlled — depth sources, preprocessing, tracking and publishing; mmt-controlled is a thin main over it.
find_package(PCL 1.13 REQUIRED COMPONENTS common filters search octree kdtree tracking sample_consensus)
# PCL's io and segmentation components drag in VTK, whose exported targets need MPI for C (a language this
# project does not enable); the PCD/PLY/OBJ readers and the clustering need none of that, so link the
# libraries themselves.
find_library(PCL_IO_LIBRARY pcl_io REQUIRED)
find_library(PCL_IO_PLY_LIBRARY pcl_io_ply REQUIRED)
find_library(PCL_SEGMENTATION_LIBRARY pcl_segmentation REQUIRED)
find_package(OpenMP REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FREENECT REQUIRED IMPORTED_TARGET libfreenect)
pkg_check_modules(OPENNI2 REQUIRED IMPORTED_TARGET libopenni2)

set(MMT_CONTROLLED_SOURCES
  box_likelihood.cpp controlled_node.cpp metrics.cpp particle_filter.cpp pcl_tracker.cpp track_eval.cpp
  tracker_factory.cpp preprocess.cpp synthetic_scene.cpp tracker.cpp
  detection.cpp loss_monitor.cpp object_library.cpp view.cpp
  sources/freenect_source.cpp sources/openni_source.cpp sources/pcd_header.cpp sources/pcd_sequence.cpp)
add_library(mmt_controlled STATIC ${MMT_CONTROLLED_SOURCES})
add_library(mmt::controlled ALIAS mmt_controlled)
# PCL types appear in this library's headers (clouds), so its include dirs travel with it; nothing outside the
# controlled domain links PCL.
target_include_directories(mmt_controlled SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})
target_compile_definitions(mmt_controlled PUBLIC ${PCL_DEFINITIONS})
target_link_libraries(mmt_controlled
  PUBLIC mmt::common mmt::view mmt::remote_world mmt::slave pcl_common
  PRIVATE mmt::warnings pcl_tracking pcl_filters pcl_search pcl_octree pcl_kdtree OpenMP::OpenMP_CXX
          ${PCL_IO_LIBRARY} ${PCL_IO_PLY_LIBRARY} ${PCL_SEGMENTATION_LIBRARY} pcl_sample_consensus yaml-cpp PkgConfig::FREENECT PkgConfig::OPENNI2)
# The object library --object NAME reads unless --objects names another file.
target_compile_definitions(mmt_controlled PRIVATE
  MMT_OBJECT_LIBRARY_FILE="${CMAKE_CURRENT_SOURCE_DIR}/objects.yaml")

add_executable(mmt-controlled main.cpp)
target_link_libraries(mmt-controlled PRIVATE mmt::controlled mmt::warnings)

# The likelihood loop is the tracker's hot path: let the compiler vectorise it.
set_source_files_properties(box_likelihood.cpp PROPERTIES COMPILE_OPTIONS "-O3")

add_executable(mmt-track-eval track_eval_main.cpp)
target_link_libraries(mmt-track-eval PRIVATE mmt::controlled mmt::warnings)
