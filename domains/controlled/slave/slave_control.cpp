#include "domains/controlled/slave/slave_control.hpp"

#include <algorithm>

#include "common/error.hpp"

namespace mmt::controlled {
namespace {
std::array<double, 3> plain(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
}  // namespace

SlaveControl::SlaveControl(const SlaveConfig& config, Plant& plant, SlaveChannels& channels)
    : config_(config), plant_(plant), channels_(channels), gate_(config.workspace, config.command_timeout_s),
      controller_(config.impedance), hold_at_(plant.tool().position) {
  MMT_THROW_UNLESS(config.command_timeout_s > 0.0, "--slave-command-timeout must be > 0");
  MMT_THROW_UNLESS(config.handover_speed_m_s > 0.0, "--slave-handover-speed must be > 0");
  MMT_THROW_UNLESS(config.rate_hz > 0.0 && config.publish_every >= 1, "slave rate must be > 0");
  MMT_THROW_UNLESS(plant.object_count() >= 0 && plant.object_count() <= Plant::kMaxObjects,
                   "slave: a plant of at most 8 objects");
  controller_.reset(hold_at_);
  if (config.estimation) {
    MMT_THROW_UNLESS(static_cast<int>(config.priors.size()) == plant.object_count(),
                     "estimation: one prior per box of the remote world");
    observers_.reserve(config.priors.size());
    for (const FrictionMassConfig& prior : config.priors) observers_.emplace_back(config.observer, prior);
  }
  for (auto& m : moving_ns_) m.store(-1);
  converged_s_.fill(-1.0);
  tool_.store({plain(hold_at_), {}, -1});
  recent_tool_.fill(hold_at_);
  channels_.owner.store(gate_.owner());
}

SlaveReading SlaveControl::reading() const {
  const PlainReading p = tool_.load().value_or(PlainReading{});
  return {{p.position[0], p.position[1], p.position[2]}, {p.force[0], p.force[1], p.force[2]}, p.contact_id};
}

void SlaveControl::observe_motion(int index, Nanos stamp_ns) {
  if (index >= 0 && index < static_cast<int>(moving_ns_.size())) moving_ns_[static_cast<std::size_t>(index)].store(stamp_ns);
}

std::optional<SlaveEstimate> SlaveControl::estimate(int index) const {
  if (index < 0 || index >= static_cast<int>(observers_.size())) return std::nullopt;
  return estimates_[static_cast<std::size_t>(index)].load();
}

void SlaveControl::tick(Nanos now_ns) {
  take_commands(now_ns);
  const std::optional<Command> cmd = gate_.current(now_ns);
  const ToolState& tool = plant_.tool();
  if (!cmd && !holding_) {  // the commands stopped: hold still where the tool is
    hold_at_ = tool.position;
    ++stats_.holds;
    window_jump_m_ = 0.0;
  }
  if (cmd && holding_) controller_.reset(tool.position);  // resume from where the tool is, not from a jump
  follow_handover();
  holding_ = !cmd;
  if (holding_) ++stats_.hold_ticks;
  const Eigen::Vector3d target = cmd ? cmd->position : hold_at_;
  const double dt = 1.0 / config_.rate_hz;
  const Eigen::Vector3d f = controller_.update(target, tool.position, tool.velocity, dt, tool.contact_force);
  stats_.max_actuation_n = std::max(stats_.max_actuation_n, f.norm());
  stats_.saturated_ticks += controller_.saturated() ? 1 : 0;
  plant_.step(f);
  const ToolState& after = plant_.tool();
  track_handover(after.position);
  tool_.store({plain(after.position), plain(after.contact_force), after.contact_id});
  if (after.contact_id >= 0) contact_force_mn_.record(static_cast<std::int64_t>(after.contact_force.norm() * 1e3));
  else if (cmd) tracking_error_um_.record(static_cast<std::int64_t>((after.position - cmd->position).norm() * 1e6));
  estimate_tick(now_ns, dt);
  channels_.owner.store(gate_.owner());
  if (++stats_.ticks % static_cast<std::uint64_t>(config_.publish_every) == 0) publish(now_ns, cmd);
}

// Every command the I/O thread took since the last tick, in order; arrival is measured here, on this host's clock.
void SlaveControl::take_commands(Nanos now_ns) {
  while (std::optional<CommandSample> c = channels_.commands.pop()) gate_.offer(c->state, c->writer, now_ns);
}

// A new owner: catch up with its hand slowly.
void SlaveControl::follow_handover() {
  if (gate_.handovers() == seen_handovers_) return;
  seen_handovers_ = gate_.handovers();
  const Handover& h = gate_.last_handover();
  stats_.max_handover_gap_s = std::max(stats_.max_handover_gap_s, to_seconds(h.first_to_ns - h.last_from_ns));
  controller_.cap_speed(config_.handover_speed_m_s);
  catching_up_ = true;
}

// The tool's largest move over kJumpWindow ticks, from the start of a hold through a hand-over's catch-up.
void SlaveControl::track_handover(const Eigen::Vector3d& tool_position) {
  Eigen::Vector3d& oldest = recent_tool_[stats_.ticks % kJumpWindow];
  if (holding_ || catching_up_) window_jump_m_ = std::max(window_jump_m_, (tool_position - oldest).norm());
  oldest = tool_position;
  if (catching_up_ && !holding_ && controller_.lag_m() < 0.0005) {
    catching_up_ = false;
    controller_.cap_speed(0.0);
    stats_.max_handover_jump_m = std::max(stats_.max_handover_jump_m, window_jump_m_);
  }
}

// Every object's observer sees every tick (its filters run on), but only the touched object learns.
void SlaveControl::estimate_tick(Nanos now_ns, double dt) {
  if (start_ns_ == 0) start_ns_ = now_ns;
  const ToolState& tool = plant_.tool();
  for (std::size_t i = 0; i < observers_.size(); ++i) {
    const Nanos moving = moving_ns_[i].load(std::memory_order_relaxed);
    const double age = moving > 0 ? to_seconds(now_ns - moving) : -1.0;
    const std::uint32_t id = plant_.object_id(static_cast<int>(i));
    const bool touching = tool.contact_id == static_cast<int>(id);
    PushObserver& o = observers_[i];
    if (!o.update(tool.contact_force, tool.velocity, controller_.reference_velocity(), touching, age, dt)) continue;
    SlaveEstimate e{o.estimator().estimate(), o.sliding_s(), converged_s_[i]};
    const double enough = config_.confident_at;
    if (e.converged_after_s < 0.0 && e.parameters.friction_confidence >= enough && e.parameters.mass_confidence >= enough)
      e.converged_after_s = converged_s_[i] = to_seconds(now_ns - start_ns_);
    estimates_[i].store(e);
    const EstimationSample row{now_ns, id, o.last_push_n(), o.last_accel_m_s2(), o.last_instrument_m_s2(),
                               o.last_down_n(), e.parameters};
    if (!channels_.estimation.push(row)) channels_.estimation_dropped.fetch_add(1, std::memory_order_relaxed);
  }
}

void SlaveControl::publish(Nanos now_ns, const std::optional<Command>& cmd) {
  const ToolState& tool = plant_.tool();
  StateSample s;
  s.stamp_ns = now_ns;
  s.command_seq = cmd ? cmd->seq : 0;
  s.holding = !cmd;
  s.commanded = plain(cmd ? cmd->position : hold_at_);
  s.tool = plain(tool.position);
  s.contact_force = plain(tool.contact_force);
  s.contact_id = tool.contact_id;
  s.following = gate_.owner();
  s.handovers = static_cast<std::uint32_t>(gate_.handovers());
  if (!channels_.states.push(s)) channels_.states_dropped.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace mmt::controlled
