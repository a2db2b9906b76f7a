# Benchmarks: executables that print figures and write JSON; never pass/fail on timing, not registered with ctest.

# One-way DDS latency of poses and operator state over loopback UDP and SHM (issue 6).
add_executable(mmt-bench-latency latency_bench.cpp)
target_link_libraries(mmt-bench-latency PRIVATE mmt::common mmt::warnings)

# Haptic loop period and compute, proxy + physics compute, force continuity under corrections, penetration (issue 5).
add_executable(mmt-bench-haptic haptic_bench.cpp)
target_link_libraries(mmt-bench-haptic PRIVATE mmt::master mmt::warnings)

# Preprocessing time per stage at 5, 10 and 20 mm leaves, first-frame RANSAC and detection (issue 3).
add_executable(mmt-bench-preprocess preprocess_bench.cpp)
target_link_libraries(mmt-bench-preprocess PRIVATE mmt::sensing mmt::sim mmt::warnings)

# Tracking time per stage, ours beside pcl-kld, on one and two threads; ratio in the same run (issue 16); meshes
# against their boxes (issue 17). The target is bench-tracker, the program mmt-bench-tracker: a target named
# mmt…track… reads, to the rooms check, as a tracking library, and this one links the simulator (as it must, to
# render its frames) while the tracking library itself must not.
add_executable(bench-tracker tracker_bench.cpp)
set_target_properties(bench-tracker PROPERTIES OUTPUT_NAME mmt-bench-tracker)
target_link_libraries(bench-tracker PRIVATE mmt::tracking mmt::sensing mmt::sim mmt::warnings)
