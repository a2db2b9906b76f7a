# mmt::plant — the plant interface (plant.hpp): what the slave needs of the robot it drives. Header only; the
# simulated remote world (mmt::sim) implements it, so the slave links no simulator.
add_library(mmt_plant INTERFACE)
add_library(mmt::plant ALIAS mmt_plant)
target_include_directories(mmt_plant INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(mmt_plant INTERFACE Eigen3::Eigen)

# mmt::slave — the slave (controller model C') of teleoperation: the command gate, the impedance controller, the
# contact fusion, the 1 kHz control (slave_control: no DDS, no I/O) on a Plant, and the slave with its I/O thread
# over DDS. No PCL: the fuzz target links it alone.
add_library(mmt_slave STATIC command_gate.cpp contact_fusion.cpp impedance.cpp slave_control.cpp slave.cpp)
add_library(mmt::slave ALIAS mmt_slave)
target_include_directories(mmt_slave PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mmt_slave PUBLIC mmt::common mmt::plant mmt::estimation PRIVATE mmt::warnings)
