# mmt::tracking — the tracking seam (tracker.hpp) and its implementations: the particle-filter family with the
# box likelihood and the IMM fusion (imm.hpp), PCL's KLD tracker, the factory, the loss monitor, mesh detection, and
# the set of tracks of a run (track_set.hpp: start-up detection, loss, re-detection; shared by mmt-controlled and
# mmt-track-eval). Links neither sim nor eval: a tracker cannot reach ground truth, even by mistake.
add_library(mmt_tracking STATIC tracker.cpp object_likelihood.cpp imm.cpp distance_field.cpp mesh_detection.cpp
  particle_filter.cpp pcl_tracker.cpp tracker_factory.cpp loss_monitor.cpp track_set.cpp)
add_library(mmt::tracking ALIAS mmt_tracking)
target_include_directories(mmt_tracking PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mmt_tracking
  PUBLIC mmt::sensing
  PRIVATE mmt::warnings pcl_tracking pcl_filters pcl_search pcl_octree pcl_kdtree OpenMP::OpenMP_CXX)
# The likelihood loop is the tracker's hot path: let the compiler vectorise it.
set_source_files_properties(object_likelihood.cpp distance_field.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno")
