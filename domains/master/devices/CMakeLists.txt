# mmt::devices — the haptic devices behind one interface (haptic_device.hpp): the simulated operator (the
# default), the 3Dconnexion SpaceMouse over hidapi (input only) and the Novint Falcon over libusb (its USB traffic
# on an I/O thread). hidapi and libusb stay PRIVATE: no header here includes them.
# mmt::device_interface is that interface alone: what the master's real-time core links (no driver, no hidapi).
add_library(mmt_device_interface INTERFACE)
add_library(mmt::device_interface ALIAS mmt_device_interface)
target_include_directories(mmt_device_interface INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(mmt_device_interface INTERFACE mmt::common_core)
add_library(mmt_devices STATIC falcon.cpp sim_device.cpp spacemouse.cpp)
add_library(mmt::devices ALIAS mmt_devices)
target_include_directories(mmt_devices PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mmt_devices PUBLIC mmt::device_interface mmt::common_core PRIVATE mmt::warnings PkgConfig::HIDAPI PkgConfig::LIBUSB)
