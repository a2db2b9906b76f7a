# mmt::master — the master node around the real-time core: DDS input (NetworkInput) and output, the telemetry
# thread (commands to the slave, status, logs, model error, transparency), the view, the command line.
add_library(mmt_master STATIC
  command_channel.cpp face_observer.cpp master_args.cpp master_node.cpp master_summary.cpp model_error.cpp network_input.cpp
  network_thread.cpp status_publisher.cpp telemetry.cpp transparency.cpp view.cpp)
add_library(mmt::master ALIAS mmt_master)
target_include_directories(mmt_master PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mmt_master
  PUBLIC mmt::master_model mmt::common mmt::view mmt::devices
  PRIVATE mmt::warnings yaml-cpp)
# --sim-target NAME is checked against the default object library's names (the controlled side's --object NAME).
set_source_files_properties(master_args.cpp PROPERTIES COMPILE_DEFINITIONS
  MMT_OBJECT_LIBRARY_FILE="${PROJECT_SOURCE_DIR}/domains/controlled/sensing/objects.yaml")

add_executable(mmt-master main.cpp)
target_link_libraries(mmt-master PRIVATE mmt::master mmt::warnings)
