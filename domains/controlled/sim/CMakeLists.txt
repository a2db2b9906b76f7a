# mmt::sim — the simulated world: the synthetic Kinect scene and source (scripted scenarios, or the live remote
# world) and the remote world of teleoperation (Bullet, double precision: boxes with the world's own friction
# and mass, the slave's tool: the slave's Plant in simulation). With recordings, the only producers of ground
# truth. Bullet stays PRIVATE.
add_library(mmt_sim STATIC synthetic_scene.cpp mesh_raycaster.cpp remote_world.cpp)
add_library(mmt::sim ALIAS mmt_sim)
target_include_directories(mmt_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(mmt_sim SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
set_source_files_properties(remote_world.cpp PROPERTIES COMPILE_DEFINITIONS BT_USE_DOUBLE_PRECISION)
target_link_libraries(mmt_sim PUBLIC mmt::sensing mmt::plant PRIVATE mmt::warnings ${MMT_BULLET_LIBRARIES})
