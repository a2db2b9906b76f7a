# The master domain in three rooms:
#   devices/  the haptic devices behind one interface (simulated operator, SpaceMouse, Falcon);
#   model/    mmt::master_model, the real-time core: the Bullet local model, the god-object proxy, the 1 kHz
#             haptic loop and its mailbox. No DDS, no node code (the build refuses the link: it links only
#             mmt::common_core and mmt::device_interface);
#   node/     mmt::master, the node around it: DDS input and output, evaluation, transparency, the view, the CLI.
# Bullet (double precision, MMT_BULLET_LIBRARIES) is found at the top level: the remote world uses it too.

# Device drivers: hidapi (hidraw backend) for the SpaceMouse, libusb-1.0 for the Falcon's FTDI chip.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HIDAPI REQUIRED IMPORTED_TARGET hidapi-hidraw)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)

add_subdirectory(devices)
add_subdirectory(model)
add_subdirectory(node)
