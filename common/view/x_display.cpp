#include "common/view/x_display.hpp"

#include <X11/Xlib.h>

namespace mmt::view {

bool x_display_answers(const char* display) {
  ::Display* x = XOpenDisplay(display);
  if (x == nullptr) return false;
  XCloseDisplay(x);
  return true;
}

}  // namespace mmt::view
