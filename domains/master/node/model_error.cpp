#include "domains/master/node/model_error.hpp"

#include <cmath>

namespace mmt::master {

ModelErrorMeter::ModelErrorMeter(const std::string& log_dir, double max_truth_age_s)
    : max_truth_age_s_(max_truth_age_s),
      log_(log_dir, "model",
           "stamp_ns,object_id,model_x,model_y,model_z,truth_x,truth_y,truth_z,error_mm,quality,pose_age_ms") {}

double ModelErrorMeter::model_displacement_m(int slot) const {
  const auto k = static_cast<std::size_t>(slot);
  return first_model_[k] ? (last_model_[k].position - first_model_[k]->position).norm() : 0.0;
}

void ModelErrorMeter::measure(const ModelMailbox& mailbox, const TruthBoard& truth_board, int touching, Nanos now) {
  for (int slot = 0; slot < mailbox.object_count(); ++slot) {
    const auto i = static_cast<std::size_t>(slot);
    const auto model = mailbox.model(slot).load();
    if (model) {
      if (!first_model_[i]) first_model_[i] = model->pose();
      last_model_[i] = model->pose();
    }
    const auto truth = truth_board.slot(slot).load();
    const auto target = mailbox.target(slot).load();
    const double age_ms = target ? to_millis(now - target->capture_ns) : -1.0;
    if (target) pose_age_us_.record((now - target->capture_ns) / 1000);
    if (!truth || !model) continue;
    // The truth was captured a while ago: carry it to now with its own velocity, and only judge the model
    // while the truth stream is live (once it stops nobody knows where the real object is).
    if (truth->seq != truth_seq_[i]) {
      truth_seq_[i] = truth->seq;
      truth_seen_ns_[i] = now;
    }
    const double truth_age_s = to_seconds(now - truth->capture_ns);
    if (to_seconds(now - truth_seen_ns_[i]) > kMaxTruthGapS || truth_age_s > max_truth_age_s_) {
      ++stale_;
      continue;
    }
    Pose truth_now = truth->pose();
    truth_now.position += truth->velocity() * truth_age_s;
    const Symmetry symmetry = mailbox.symmetry(slot);
    const Pose& frame = mailbox.symmetry_frame(slot);
    // The model's pose among those that look the same, closest to the truth (a mesh's about its own centre).
    const Pose model_pose = closest_symmetric(model->pose(), truth_now, symmetry, frame);
    const double err = translation_distance(truth_now, model_pose);
    track_rest(i, truth_now, model_pose, now);
    if (touching > 0 && static_cast<std::uint32_t>(touching) == mailbox.object_id(slot))
      contact_error_mdeg_.record(
          static_cast<std::int64_t>(rotation_angle(truth_now, model_pose) * 180.0 / M_PI * 1e3));
    error_um_.record(static_cast<std::int64_t>(err * 1e6));
    log_.row("%lld,%u,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.3f,%.3f,%.2f", static_cast<long long>(now),
             mailbox.object_id(slot), model->position[0], model->position[1], model->position[2],
             truth_now.position.x(), truth_now.position.y(), truth_now.position.z(), err * 1e3,
             target ? target->quality : 0.0f, age_ms);
  }
}

void ModelErrorMeter::track_rest(std::size_t i, const Pose& truth, const Pose& model, Nanos now) {
  if (rest_since_[i] == 0 || (truth.position - rest_anchor_[i].position).norm() > kRestTolM ||
      rotation_angle(rest_anchor_[i], truth) > 0.2 * M_PI / 180.0) {
    rest_anchor_[i] = truth;
    rest_since_[i] = now;
    return;
  }
  if (to_seconds(now - rest_since_[i]) < kRestS) return;
  final_[i] = {true, translation_distance(truth, model) * 1e3,
               rotation_angle(truth, model) * 180.0 / M_PI};
}

}  // namespace mmt::master
