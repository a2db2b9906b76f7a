# mmt::common_core — what every room may use, real-time cores included: errors, time and rate loops, lock-free
# hand-offs, histograms, geometry and the environment frame, summaries, logging, threads. No DDS, no I/O beyond
# logs: the master's model links only this.
add_library(mmt_common_core STATIC
  csv_log.cpp error.cpp geometry.cpp histogram.cpp log.cpp main_support.cpp rate_loop.cpp realtime_loop.cpp signals.cpp
  summary.cpp
  thread.cpp time.cpp worker_pool.cpp)
add_library(mmt::common_core ALIAS mmt_common_core)
target_include_directories(mmt_common_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mmt_common_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads
                                      PRIVATE mmt::warnings)

# mmt::common — what both domains' nodes use on top: the DDS facade, the IDL types, CLI parsing and the in-process
# network emulator.
add_library(mmt_common STATIC
  cli.cpp
  dds/dds_log.cpp dds/participant.cpp dds/qos_check.cpp dds/validate.cpp netem/netem_model.cpp netem/netem_spec.cpp netem/netem_transport.cpp)
add_library(mmt::common ALIAS mmt_common)
target_include_directories(mmt_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mmt_common PUBLIC mmt::common_core mmt::idl PRIVATE mmt::warnings)
target_compile_definitions(mmt_common PUBLIC MMT_DEFAULT_QOS_FILE="${MMT_DEFAULT_QOS_FILE}")
