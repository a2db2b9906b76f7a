#include "domains/controlled/node/view.hpp"

#include <cmath>
#include <cstdio>

namespace mmt::controlled {
namespace {

constexpr int kFrameStride = 4;  // every fourth pixel of each row and column: ~19k points of a VGA frame

// Points on the six faces of a box centred at the origin, about `spacing` apart.
std::vector<Eigen::Vector3f> box_surface(const Eigen::Vector3d& size, double spacing) {
  std::vector<Eigen::Vector3f> out;
  const Eigen::Vector3d h = size / 2;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    const int nu = std::max(2, static_cast<int>(std::ceil(size[u] / spacing)) + 1);
    const int nv = std::max(2, static_cast<int>(std::ceil(size[v] / spacing)) + 1);
    for (const double side : {-1.0, 1.0}) {
      for (int i = 0; i < nu; ++i) {
        for (int j = 0; j < nv; ++j) {
          Eigen::Vector3d p;
          p[axis] = side * h[axis];
          p[u] = -h[u] + size[u] * i / (nu - 1);
          p[v] = -h[v] + size[v] * j / (nv - 1);
          out.push_back(p.cast<float>());
        }
      }
    }
  }
  return out;
}

view::ViewConfig make_config(const view::ViewOptions& options, const Intrinsics& in) {
  view::ViewConfig vc;
  vc.title = "mmt-controlled";
  vc.options = options;
  // The camera of the view is the depth camera: same pose, same vertical field of view, same aspect.
  vc.width = in.width;
  vc.height = in.height;
  vc.camera.vertical_fov_deg = 2 * std::atan(in.height / (2 * in.fy)) * 180 / M_PI;
  return vc;
}

}  // namespace

ControlledView::ControlledView(const view::ViewOptions& options, const Intrinsics& in,
                               const Eigen::Vector3d& box_size_m, double leaf_m)
    : box_size_m_(box_size_m),
      model_points_(box_surface(box_size_m, leaf_m)),
      view_(make_config(options, in), [this](view::Scene& s) { return fill(s); }) {}

bool ControlledView::fill(view::Scene& scene) {
  std::optional<ControlledViewState> s = latest_.take();
  if (!s) return false;

  scene = {};
  view::PointLayer frame{"frame", {}, {0.42, 0.45, 0.5}, 2};
  if (s->frame) {
    const Cloud& c = *s->frame;
    for (std::uint32_t y = 0; y < c.height; y += kFrameStride)
      for (std::uint32_t x = 0; x < c.width; x += kFrameStride)
        if (const auto& p = c.at(x, y); std::isfinite(p.z)) frame.points.emplace_back(p.x, p.y, p.z);
  }
  view::PointLayer object{"object", {}, {0.2, 0.9, 0.35}, 3};
  if (s->object)
    for (const auto& p : *s->object) object.points.emplace_back(p.x, p.y, p.z);
  view::PointLayer model{"model", {}, {1.0, 0.5, 0.0}, 4};
  const Eigen::Isometry3f t = s->pose_in_sensor.isometry().cast<float>();
  for (const Eigen::Vector3f& p : model_points_) model.points.push_back(t * p);
  scene.points = {std::move(frame), std::move(object), std::move(model)};
  if (s->truth_in_sensor)
    scene.boxes.push_back({"truth", *s->truth_in_sensor, box_size_m_, {1, 1, 1}, view::BoxStyle::Wireframe});
  scene.marker = s->truth_in_sensor ? s->truth_in_sensor->position : s->pose_in_sensor.position;

  char line[160];
  const int n = std::snprintf(line, sizeof line, "%.1f fps | tracking %.1f ms | %d particles", s->frame_rate_hz, s->tracking_ms,
                              s->particles);
  if (s->error_mm && n > 0 && n < static_cast<int>(sizeof line))
    std::snprintf(line + n, sizeof line - static_cast<std::size_t>(n), " | error %.1f mm", *s->error_mm);
  scene.overlay = line;
  return true;
}

}  // namespace mmt::controlled
