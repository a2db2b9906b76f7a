# mmt::master — the operator side: Bullet local model (PhysicsWorld), god-object sphere proxy, haptic device
# interface, the simulated operator and the SpaceMouse and Falcon drivers. Bullet, hidapi and libusb stay
# PRIVATE: no public header here includes them.
find_package(Bullet REQUIRED MODULE)  # MODULE, not CONFIG: Debian's BulletConfig.cmake is broken

# Double-precision Bullet (Debian ships it beside the float build as libBullet*-float64). In float, GJK
# mis-resolves sphere-vs-box sweeps near box faces (hits reported millimetres inside the box, or none at all),
# which lets the proxy fall through; in double they are exact. BT_USE_DOUBLE_PRECISION must match the libraries,
# and only this library's sources include Bullet, so the definition stays PRIVATE.
find_library(MMT_BULLET_DYNAMICS_F64 BulletDynamics-float64)
find_library(MMT_BULLET_COLLISION_F64 BulletCollision-float64)
find_library(MMT_BULLET_MATH_F64 LinearMath-float64)
if(NOT MMT_BULLET_DYNAMICS_F64 OR NOT MMT_BULLET_COLLISION_F64 OR NOT MMT_BULLET_MATH_F64)
  message(FATAL_ERROR "mmt::master needs double-precision Bullet (libBulletDynamics-float64, "
                      "libBulletCollision-float64, libLinearMath-float64; Debian: libbullet-dev)")
endif()
set(MMT_BULLET_LIBRARIES ${MMT_BULLET_DYNAMICS_F64} ${MMT_BULLET_COLLISION_F64} ${MMT_BULLET_MATH_F64})

# Device drivers: hidapi (hidraw backend) for the SpaceMouse, libusb-1.0 for the Falcon's FTDI chip.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HIDAPI REQUIRED IMPORTED_TARGET hidapi-hidraw)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)

set(MMT_MASTER_SOURCES
  falcon.cpp
  haptic_loop.cpp
  haptic_proxy.cpp
  master_node.cpp
  model_mailbox.cpp
  network_input.cpp
  physics_world.cpp
  sim_device.cpp
  spacemouse.cpp
  view.cpp)

add_library(mmt_master STATIC ${MMT_MASTER_SOURCES})
add_library(mmt::master ALIAS mmt_master)
target_include_directories(mmt_master PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(mmt_master SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
target_compile_definitions(mmt_master PRIVATE BT_USE_DOUBLE_PRECISION)
target_link_libraries(mmt_master
  PUBLIC mmt::common mmt::view
  PRIVATE mmt::warnings ${MMT_BULLET_LIBRARIES} PkgConfig::HIDAPI PkgConfig::LIBUSB)

add_executable(mmt-master main.cpp)
target_link_libraries(mmt-master PRIVATE mmt::master mmt::warnings)
