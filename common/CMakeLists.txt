# mmt::common — what both domains use: DDS facade, time and rate loops, lock-free hand-offs, histograms,
# geometry and the environment frame, CLI parsing, summaries, logging, the in-process network emulator.
add_library(mmt_common STATIC
  cli.cpp csv_log.cpp error.cpp geometry.cpp histogram.cpp log.cpp main_support.cpp rate_loop.cpp signals.cpp summary.cpp
  thread.cpp time.cpp worker_pool.cpp
  dds/dds_log.cpp dds/participant.cpp dds/qos_check.cpp dds/validate.cpp netem/netem_model.cpp netem/netem_spec.cpp netem/netem_transport.cpp)
add_library(mmt::common ALIAS mmt_common)
target_include_directories(mmt_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mmt_common PUBLIC mmt::idl Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads
                                 PRIVATE mmt::warnings)
target_compile_definitions(mmt_common PUBLIC MMT_DEFAULT_QOS_FILE="${MMT_DEFAULT_QOS_FILE}")
