#include "domains/master/node/telemetry.hpp"

namespace mmt::master {
namespace {

// Model error is measured against ground truth no older than this (a few frames at 30 Hz) plus the emulated
// one-way delay (--netem), so the truth is never carried forward far past a stall or the end of its stream.
constexpr double kMaxTruthAgeS = 0.2;

double max_truth_age_s(const MasterConfig& c) {
  return kMaxTruthAgeS +
         (c.common.netem ? to_seconds(c.common.netem->delay_ns + 3 * c.common.netem->jitter_ns) : 0.0);
}

}  // namespace

Telemetry::Telemetry(const MasterConfig& c, dds::Participant& participant, HapticLoop& loop, ModelMailbox& mailbox,
                     const TruthBoard* truth, const NetworkCounters& counters, NetworkThread& network,
                     MasterView* view)
    : loop_(loop), mailbox_(mailbox), truth_(truth), counters_(counters), network_(network), view_(view),
      commands_(c, participant, loop),
      status_(participant),
      haptic_log_(c.common.log_dir, "haptic",
                  "tick,stamp_ns,gap_us,device_x,device_y,device_z,proxy_x,proxy_y,proxy_z,force_x,force_y,"
                  "force_z,contact_id"),
      transparency_(c.common.log_dir),
      use_faces_(c.slave_faces),
      model_error_(truth ? std::make_unique<ModelErrorMeter>(c.common.log_dir, max_truth_age_s(c)) : nullptr) {}

void Telemetry::step() {
  drain_haptic();
  if (view_) {
    if (latest_) view_haptic_ = latest_;
    view_->offer(mailbox_, truth_, view_haptic_);
  }
  send_operator();
  while (auto s = network_.input().slave_states().pop())
    if (commands_.on_slave_state(*s)) {  // only our commands: pairs for transparency, faces for the model
      transparency_.received(*s);
      if (use_faces_) place_face(*s);
    }
  commands_.update(network_.slave_present());
  if (model_error_) model_error_->measure(mailbox_, *truth_, touching_, wall_now_ns());
}

void Telemetry::publish_status(Nanos start, const std::string& fault) {
  status_.publish({.uptime_s = to_seconds(mono_now_ns() - start),
                   .fault = fault,
                   .stale_objects = loop_.stale_objects(),
                   .samples_out = commands_.published()},
                  counters_, network_.pose_health());
}

void Telemetry::place_face(const SlaveSample& s) {
  const auto face = faces_.on_slave_state(s);
  if (!face) return;
  if (const auto slot = mailbox_.slot_of(face->object_id)) mailbox_.face(*slot).store(face->sample);
}

void Telemetry::drain_haptic() {
  while (auto t = loop_.telemetry().pop()) {
    if (haptic_log_.enabled())
      haptic_log_.row("%llu,%lld,%.1f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.4f,%.4f,%.4f,%d",
                      static_cast<unsigned long long>(t->tick), static_cast<long long>(t->stamp_ns),
                      to_micros(t->gap_ns), t->device[0], t->device[1], t->device[2], t->proxy[0], t->proxy[1],
                      t->proxy[2], t->force[0], t->force[1], t->force[2], t->contact_id);
    latest_ = t;
    status_.on_tick(t->tick, t->stamp_ns);
  }
}

void Telemetry::send_operator() {
  if (!latest_) return;
  commands_.send(*latest_);
  faces_.sent(*latest_);
  touching_ = latest_->contact_id;
  const int push = pushes_.on_sample(latest_->stamp_ns, latest_->contact_id, mailbox_, truth_);
  transparency_.sent(latest_->tick, Eigen::Vector3d(latest_->force.data()), latest_->contact_id, push);
  latest_.reset();
}

}  // namespace mmt::master
