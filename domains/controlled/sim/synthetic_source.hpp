#pragma once
// FrameSource over the built-in synthetic Kinect scene: frame i is SyntheticScene::render(i), endless (or up to
// `frames`); stamps are left to the caller.
#include "domains/controlled/sensing/source.hpp"
#include <functional>

#include "domains/controlled/sim/synthetic_scene.hpp"

namespace mmt::controlled {

class SyntheticSource final : public FrameSource {
 public:
  //! With `live`, each frame renders the world it returns (teleop: the remote world as it is now).
  using LiveWorld = std::function<SyntheticScene::LiveWorld()>;
  explicit SyntheticSource(const SyntheticConfig& config, LiveWorld live = {}) : scene_(config), live_(std::move(live)) {}
  std::optional<Frame> next() override {
    const std::uint64_t i = index_++;
    return live_ ? scene_.render_world(i, live_()) : scene_.render(i);
  }
  const Intrinsics& intrinsics() const override { return scene_.config().intrinsics; }
  bool self_paced() const override { return false; }
  std::string description() const override {
    return std::string("synthetic:") + scenario_name(scene_.config().scenario);
  }
  std::vector<FurtherObject> further_objects() const override {
    std::vector<FurtherObject> out;
    if (const auto second = scene_.second_box_in_world())
      out.push_back({scene_.config().second_box_size_m, scene_.sensor_in_world().inverse() * *second, nullptr, "",
                     Symmetry::Box});
    for (std::size_t k = 0; k < scene_.still_objects().size(); ++k) {
      const auto& o = scene_.still_objects()[k];
      out.push_back({o.size_m, scene_.sensor_in_world().inverse() * scene_.still_object_in_world(k), o.mesh, o.name,
                     o.symmetry});
    }
    return out;
  }
  const SyntheticScene& scene() const { return scene_; }

 private:
  SyntheticScene scene_;
  LiveWorld live_;
  std::uint64_t index_ = 0;
};

}  // namespace mmt::controlled
