#include "domains/master/node/view.hpp"

#include <algorithm>
#include <cstdio>

namespace mmt::master {
namespace {

constexpr double kForceScaleMPerN = 0.01;
// From the front right and above, relative to what it looks at.
const Eigen::Vector3d kCameraOffset{0.3, -0.42, 0.3};

view::ViewConfig make_config(const view::ViewOptions& options) {
  view::ViewConfig vc;
  vc.title = "mmt-master";
  vc.options = options;
  vc.width = 960;
  vc.height = 720;
  // Looking down on the workspace, z (the floor normal) up; once an object is known, at that object.
  vc.camera.focal_point = {0.0, 0.0, 0.03};
  vc.camera.position = vc.camera.focal_point + kCameraOffset;
  vc.camera.view_up = {0, 0, 1};
  vc.camera.vertical_fov_deg = 40;
  return vc;
}

Eigen::Vector3d vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

// A body as its parts' boxes (ids id, id.1, id.2, …), or as the box of its size when it has no parts.
void add_body(view::Scene& scene, const std::string& id, const Pose& pose, const Eigen::Vector3d& size,
              const DrawnShape& drawn, const view::Rgb& colour, view::BoxStyle style) {
  if (drawn.parts == 0) {
    scene.boxes.push_back({id, pose, size, colour, style});
    return;
  }
  for (int k = 0; k < drawn.parts; ++k) {
    const auto i = static_cast<std::size_t>(k);
    Pose part = pose;
    part.position = pose.position + pose.orientation * vec(drawn.centre[i]);
    scene.boxes.push_back({k == 0 ? id : id + "." + std::to_string(k), part, vec(drawn.size[i]), colour, style});
  }
}

}  // namespace

MasterView::MasterView(const view::ViewOptions& options, double proxy_radius_m)
    : proxy_radius_m_(proxy_radius_m), view_(make_config(options), [this](view::Scene& s) { return fill(s); }) {}

void MasterView::offer(ModelMailbox& mailbox, const TruthBoard* truth, const std::optional<TelemetrySample>& haptic) {
  MasterViewState s;
  s.objects = std::min(mailbox.object_count(), MasterViewState::kMaxObjects);
  for (int slot = 0; slot < s.objects; ++slot) {
    const auto i = static_cast<std::size_t>(slot);
    s.size[i] = mailbox.box_size(slot);
    s.drawn[i] = mailbox.drawn(slot);
    s.model[i] = mailbox.model(slot).load();
    if (truth) s.truth[i] = truth->slot(slot).load();
    if (const auto target = mailbox.target(slot).load())
      s.newest_capture_ns = std::max(s.newest_capture_ns, target->capture_ns);
  }
  s.haptic = haptic;
  s.stamp_ns = wall_now_ns();
  latest_.offer(s);
}

bool MasterView::fill(view::Scene& scene) {
  const std::optional<MasterViewState> s = latest_.take();
  if (!s) return false;
  if (s->haptic && last_haptic_ && s->haptic->stamp_ns > last_haptic_->stamp_ns) {
    const double rate = static_cast<double>(s->haptic->tick - last_haptic_->tick) /
                        to_seconds(s->haptic->stamp_ns - last_haptic_->stamp_ns);
    haptic_hz_ = haptic_hz_ == 0 ? rate : 0.8 * haptic_hz_ + 0.2 * rate;
  }
  if (s->haptic) last_haptic_ = s->haptic;

  scene = {};
  scene.boxes.push_back({"floor", Pose{Eigen::Vector3d(0, 0, -0.001), Eigen::Quaterniond::Identity()},
                         Eigen::Vector3d(0.8, 0.8, 0.002), {0.35, 0.37, 0.4}, view::BoxStyle::Solid});
  for (int slot = 0; slot < s->objects; ++slot) {
    const auto i = static_cast<std::size_t>(slot);
    const Eigen::Vector3d size = vec(s->size[i]);
    if (s->model[i]) {
      const std::string id = "model" + std::to_string(slot);
      add_body(scene, id, s->model[i]->pose(), size, s->drawn[i], {0.95, 0.3, 0.02}, view::BoxStyle::Solid);
      if (!scene.marker) scene.marker = s->model[i]->pose().position;
      if (!framed_) {
        view::Camera cam = make_config({}).camera;
        cam.focal_point = s->model[i]->pose().position;
        cam.position = cam.focal_point + kCameraOffset;
        scene.camera = cam;
        framed_ = true;
      }
    }
    if (s->truth[i])
      add_body(scene, "truth" + std::to_string(slot), s->truth[i]->pose(), size, s->drawn[i], {0.5, 0.8, 1.0},
               view::BoxStyle::Ghost);
  }
  char contact[64] = "free";
  if (const auto& h = s->haptic) {
    const Eigen::Vector3d device = vec(h->device), proxy = vec(h->proxy), force = vec(h->force);
    scene.spheres.push_back({"device", device, 0.006, {1, 1, 1}});
    scene.spheres.push_back({"proxy", proxy, std::max(proxy_radius_m_, 0.006), {1.0, 0.9, 0.1}});
    if (force.norm() > 0.05)
      scene.arrows.push_back({"force", device, device + force * kForceScaleMPerN, {1.0, 0.15, 0.1}});
    if (h->contact_id >= 0) std::snprintf(contact, sizeof contact, "object %d, %.1f N", h->contact_id, force.norm());
  }
  char line[200];
  const double age_ms = s->newest_capture_ns > 0 ? to_millis(s->stamp_ns - s->newest_capture_ns) : -1;
  if (age_ms >= 0)
    std::snprintf(line, sizeof line, "haptic %.0f Hz | pose age %.0f ms | contact: %s", haptic_hz_, age_ms,
                  contact);
  else
    std::snprintf(line, sizeof line, "haptic %.0f Hz | no tracked pose yet | contact: %s", haptic_hz_, contact);
  scene.overlay = line;
  return true;
}

}  // namespace mmt::master
