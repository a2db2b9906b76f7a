# The controlled domain, one room (library) per job; each folder's CMakeLists says what it holds:
#   sensing/   frames, depth sources, preprocessing, detection, the object library   (mmt::sensing)
#   sim/       the synthetic Kinect scene and the remote world: the only producers of truth besides recordings
#   tracking/  the tracker seam and its implementations                                (mmt::tracking)
#   slave/     the slave (controller model C') on a plant interface             (mmt::slave, mmt::plant)
#   estimation/ friction and mass of pushed boxes learned at the slave, the deadband   (mmt::estimation)
#   node/      the controlled node and its view; mmt-controlled                        (mmt::controlled)
#   eval/      metrics and mmt-track-eval                                              (mmt::eval)
# The build enforces the contract: tracking links neither sim nor eval (ground truth never reaches a tracker),
# and the node does not link eval. The slave links no sim either: the remote world implements its Plant.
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

add_subdirectory(sensing)
add_subdirectory(sim)
add_subdirectory(tracking)
add_subdirectory(estimation)
add_subdirectory(slave)
add_subdirectory(node)
add_subdirectory(eval)
