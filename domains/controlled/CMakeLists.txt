# mmt::controlled — depth sources, preprocessing, tracking and publishing; mmt-controlled is a thin main over it.
find_package(PCL 1.13 REQUIRED COMPONENTS common filters search octree kdtree tracking)
find_package(OpenMP REQUIRED)

set(MMT_CONTROLLED_SOURCES
  controlled_node.cpp pcl_tracker.cpp preprocess.cpp synthetic_scene.cpp tracker.cpp)
add_library(mmt_controlled STATIC ${MMT_CONTROLLED_SOURCES})
add_library(mmt::controlled ALIAS mmt_controlled)
# PCL types appear in this library's headers (clouds), so its include dirs travel with it; nothing outside the
# controlled domain links PCL.
target_include_directories(mmt_controlled SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})
target_compile_definitions(mmt_controlled PUBLIC ${PCL_DEFINITIONS})
target_link_libraries(mmt_controlled
  PUBLIC mmt::common pcl_common
  PRIVATE mmt::warnings pcl_tracking pcl_filters pcl_search pcl_octree pcl_kdtree OpenMP::OpenMP_CXX)

add_executable(mmt-controlled main.cpp)
target_link_libraries(mmt-controlled PRIVATE mmt::controlled mmt::warnings)
