# mmt::sensing — what the camera gives: frames (PCL clouds: their include dirs travel with this library), the
# depth sources (synthetic aside: sim/), preprocessing, detection and the object library. Nothing outside the
# controlled domain links PCL.
add_library(mmt_sensing STATIC preprocess.cpp detection.cpp object_library.cpp mesh.cpp mesh_file.cpp convex_parts.cpp
  sources/depth_image.cpp sources/freenect_source.cpp sources/openni_source.cpp sources/pcd_header.cpp
  sources/pcd_sequence.cpp)
find_package(PNG REQUIRED)
find_package(assimp REQUIRED)  # mesh objects (OBJ, PLY)
add_library(mmt::sensing ALIAS mmt_sensing)
target_include_directories(mmt_sensing PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(mmt_sensing SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})
target_include_directories(mmt_sensing SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})  # convex_parts: Bullet's hull
# Bullet's double-precision build (MMT_BULLET_LIBRARIES): the define must match it, in the one file that includes it.
set_source_files_properties(convex_parts.cpp PROPERTIES COMPILE_DEFINITIONS BT_USE_DOUBLE_PRECISION)
target_compile_definitions(mmt_sensing PUBLIC ${PCL_DEFINITIONS}
  MMT_OBJECT_LIBRARY_FILE="${CMAKE_CURRENT_SOURCE_DIR}/objects.yaml")  # --object NAME reads it unless --objects
target_link_libraries(mmt_sensing
  PUBLIC mmt::common pcl_common
  PRIVATE mmt::warnings pcl_filters pcl_search pcl_kdtree ${PCL_IO_LIBRARY} ${PCL_IO_PLY_LIBRARY}
          ${PCL_SEGMENTATION_LIBRARY} pcl_sample_consensus yaml-cpp PkgConfig::FREENECT PkgConfig::OPENNI2 PNG::PNG assimp::assimp
          ${MMT_BULLET_MATH_F64})
