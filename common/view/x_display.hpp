#pragma once
// Whether an X display answers, asked through Xlib before VTK is (VTK aborts on one that does not). Apart from
// scene_view.cpp, whose PCL and VTK headers Xlib's macros (None, Status, Bool) would break.
namespace mmt::view {

//! True when the X server `display` (a DISPLAY value such as ":0") accepts a connection; it is closed again.
bool x_display_answers(const char* display);

}  // namespace mmt::view
