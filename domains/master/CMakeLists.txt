# mmt::master — the operator side: Bullet local model (PhysicsWorld), god-object sphere proxy, haptic device
# interface, the simulated operator and the SpaceMouse and Falcon drivers. Bullet, hidapi and libusb stay
# PRIVATE: no public header here includes them.
# Bullet (double precision, MMT_BULLET_LIBRARIES) is found at the top level: the remote world uses it too.

# Device drivers: hidapi (hidraw backend) for the SpaceMouse, libusb-1.0 for the Falcon's FTDI chip.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HIDAPI REQUIRED IMPORTED_TARGET hidapi-hidraw)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)

add_subdirectory(devices)

set(MMT_MASTER_SOURCES
  haptic_loop.cpp
  haptic_proxy.cpp
  master_node.cpp
  model_mailbox.cpp
  network_input.cpp
  transparency.cpp
  physics_world.cpp
  view.cpp)

add_library(mmt_master STATIC ${MMT_MASTER_SOURCES})
add_library(mmt::master ALIAS mmt_master)
target_include_directories(mmt_master PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(mmt_master SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
target_compile_definitions(mmt_master PRIVATE BT_USE_DOUBLE_PRECISION)
target_link_libraries(mmt_master
  PUBLIC mmt::common mmt::view mmt::devices
  PRIVATE mmt::warnings ${MMT_BULLET_LIBRARIES})

add_executable(mmt-master main.cpp)
target_link_libraries(mmt-master PRIVATE mmt::master mmt::warnings)
