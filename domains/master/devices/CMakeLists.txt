# mmt::devices — the haptic devices behind one interface (haptic_device.hpp): the simulated operator (the
# default), the 3Dconnexion SpaceMouse over hidapi (input only) and the Novint Falcon over libusb (its USB traffic
# on an I/O thread). hidapi and libusb stay PRIVATE: no header here includes them.
add_library(mmt_devices STATIC falcon.cpp sim_device.cpp spacemouse.cpp)
add_library(mmt::devices ALIAS mmt_devices)
target_include_directories(mmt_devices PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mmt_devices PUBLIC mmt::common_core PRIVATE mmt::warnings PkgConfig::HIDAPI PkgConfig::LIBUSB)
