# mmt::slave — the slave (controller model C') of teleoperation: the command gate, the impedance controller, the
# contact fusion and the 1 kHz slave loop over DDS on the remote world. No PCL: the fuzz target links it alone.
add_library(mmt_slave STATIC command_gate.cpp contact_fusion.cpp impedance.cpp slave.cpp)
add_library(mmt::slave ALIAS mmt_slave)
target_include_directories(mmt_slave PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mmt_slave PUBLIC mmt::common mmt::sim mmt::estimation PRIVATE mmt::warnings)
