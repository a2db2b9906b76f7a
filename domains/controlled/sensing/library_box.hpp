#pragma once
// The object library's default box (objects.yaml's `box`, the thesis's experiments): its full edges, sorted longest
// (x) to shortest (z), m. The one home of that size for every configuration's default.
#include <Eigen/Core>

namespace mmt::controlled {

inline Eigen::Vector3d library_box_size_m() { return {0.21, 0.09, 0.06}; }

}  // namespace mmt::controlled
