#pragma once
// mmt-master --view: the local model as the haptic loop sees it — the floor, each body at its model pose
// (orange), the ground truth as a ghost when it is known, the device position (white), the proxy (yellow) and
// the rendered force (red arrow, 1 cm per newton) — with an overlay: haptic rate, pose age (capture of the
// newest tracked pose to now), contact. Fed by the telemetry thread from the copies it already reads (the
// mailbox's SeqLocks and the haptic telemetry ring): the haptic thread is never touched, and offer never waits.
#include <array>
#include <optional>

#include "common/view/scene_view.hpp"
#include "domains/master/model/haptic_loop.hpp"
#include "domains/master/model/model_mailbox.hpp"
#include "domains/master/node/truth_board.hpp"

namespace mmt::master {

//! A snapshot of the model, fixed-size so that offering it allocates nothing.
struct MasterViewState {
  static constexpr int kMaxObjects = 8;  //!< bodies drawn; the rest of the model is left out of the view
  int objects = 0;
  std::array<std::array<double, 3>, kMaxObjects> size{};
  std::array<DrawnShape, kMaxObjects> drawn{};  //!< a hull's or a compound's parts, object frame
  std::array<std::optional<PoseSample>, kMaxObjects> model{};
  std::array<std::optional<PoseSample>, kMaxObjects> truth{};
  std::optional<TelemetrySample> haptic;
  Nanos newest_capture_ns = 0;  //!< newest tracked pose's capture stamp, system clock
  Nanos stamp_ns = 0;           //!< when the snapshot was taken, system clock
};

class MasterView {
 public:
  MasterView(const view::ViewOptions& options, double proxy_radius_m);
  //! Telemetry thread: copies the model out of the mailbox (and the truth, with --evaluate) and offers it;
  //! never waits.
  void offer(ModelMailbox& mailbox, const TruthBoard* truth, const std::optional<TelemetrySample>& haptic);
  view::ViewStats stop() { return view_.stop(); }

 private:
  bool fill(view::Scene& scene);

  double proxy_radius_m_;
  view::LatestValue<MasterViewState> latest_;
  std::optional<TelemetrySample> last_haptic_;
  double haptic_hz_ = 0;
  bool framed_ = false;  // the camera has been pointed at the first object
  view::SceneView view_;  // last: its thread reads the members above
};

}  // namespace mmt::master
