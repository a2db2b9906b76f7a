# mmt::master_model — the master's real-time core: PhysicsWorld (Bullet local model), GodObjectProxy, HapticLoop
# and ModelMailbox. What the haptic thread may call: no DDS, no node code, no I/O, no device driver (only the
# device interface). Bullet stays PRIVATE.
add_library(mmt_master_model STATIC haptic_loop.cpp haptic_proxy.cpp model_mailbox.cpp physics_world.cpp)
add_library(mmt::master_model ALIAS mmt_master_model)
target_include_directories(mmt_master_model PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(mmt_master_model SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
target_compile_definitions(mmt_master_model PRIVATE BT_USE_DOUBLE_PRECISION)
target_link_libraries(mmt_master_model
  PUBLIC mmt::common_core mmt::device_interface
  PRIVATE mmt::warnings ${MMT_BULLET_LIBRARIES})
