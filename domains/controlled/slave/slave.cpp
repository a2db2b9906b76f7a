#include "domains/controlled/slave/slave.hpp"

#include "common/dds/convert.hpp"
#include "common/dds/names.hpp"
#include "common/error.hpp"
#include "common/log.hpp"
#include "common/rate_loop.hpp"
#include "common/summary.hpp"
#include "common/thread.hpp"
#include "domains/controlled/estimation/deadband.hpp"

namespace mmt::controlled {

Slave::Slave(const SlaveConfig& config, RemoteWorld& world, dds::Participant& participant)
    : config_(config), world_(world), participant_(participant), gate_(config.workspace, config.command_timeout_s),
      controller_(config.impedance),
      commands_(participant.make_reader<mmt::msg::OperatorState>(dds::topic::kOperator, dds::profile::kOperatorReader)),
      states_(participant.make_writer<mmt::msg::SlaveState>(dds::topic::kSlave, dds::profile::kSlaveWriter)),
      hold_at_(world.tool().position),
      log_(config.log_dir, "slave",
           "stamp_ns,command_seq,holding,command_x,command_y,command_z,tool_x,tool_y,tool_z,force_x,force_y,force_z,"
           "contact_id"),
      estimation_log_(config.estimation ? config.log_dir : std::string(), "estimation",
                      "stamp_ns,object_id,push_n,accel_m_s2,reference_accel_m_s2,down_n,friction,mass_kg,friction_confidence,"
                      "mass_confidence") {
  MMT_THROW_UNLESS(config.command_timeout_s > 0.0, "--slave-command-timeout must be > 0");
  MMT_THROW_UNLESS(config.handover_speed_m_s > 0.0, "--slave-handover-speed must be > 0");
  MMT_THROW_UNLESS(config.rate_hz > 0.0 && config.publish_every >= 1, "slave rate must be > 0");
  controller_.reset(hold_at_);
  if (config.estimation) {
    MMT_THROW_UNLESS(static_cast<int>(config.priors.size()) == world.box_count(),
                     "estimation: one prior per box of the remote world");
    observers_.reserve(config.priors.size());
    for (const FrictionMassConfig& prior : config.priors) observers_.emplace_back(config.observer, prior);
  }
  for (auto& m : moving_ns_) m.store(-1);
  converged_s_.fill(-1.0);
  tool_.store({{hold_at_.x(), hold_at_.y(), hold_at_.z()}, {}, -1});
  recent_tool_.fill(hold_at_);
}

Slave::Reading Slave::reading() const {
  const PlainReading p = tool_.load().value_or(PlainReading{});
  return {{p.position[0], p.position[1], p.position[2]}, {p.force[0], p.force[1], p.force[2]}, p.contact_id};
}

void Slave::observe_motion(int index, Nanos stamp_ns) {
  if (index >= 0 && index < static_cast<int>(moving_ns_.size())) moving_ns_[static_cast<std::size_t>(index)].store(stamp_ns);
}

std::optional<SlaveEstimate> Slave::estimate(int index) const {
  if (index < 0 || index >= static_cast<int>(observers_.size())) return std::nullopt;
  return estimates_[static_cast<std::size_t>(index)].load();
}

void Slave::run(const std::atomic<bool>& stop) {
  set_thread_name("mmt-slave");
  try {
    MonotonicClock clock;
    RateLoop loop(clock, from_seconds(1.0 / config_.rate_hz));
    loop.start();
    while (!stop.load()) {
      tick(wall_now_ns());
      loop.wait();
    }
  } catch (const std::exception& e) {
    error_ = std::string("slave: ") + e.what();
  }
}

void Slave::tick(Nanos now_ns) {
  take_commands(now_ns);
  const std::optional<Command> cmd = gate_.current(now_ns);
  const ToolState& tool = world_.tool();
  if (!cmd && !holding_) {  // the commands stopped: hold still where the tool is
    hold_at_ = tool.position;
    ++holds_;
    window_jump_m_ = 0.0;
  }
  if (cmd && holding_) controller_.reset(tool.position);  // resume from where the tool is, not from a jump
  if (gate_.handovers() != seen_handovers_) {  // a new owner: catch up with its hand slowly
    seen_handovers_ = gate_.handovers();
    const Handover& h = gate_.last_handover();
    max_handover_gap_s_ = std::max(max_handover_gap_s_, to_seconds(h.first_to_ns - h.last_from_ns));
    controller_.cap_speed(config_.handover_speed_m_s);
    catching_up_ = true;
  }
  holding_ = !cmd;
  if (holding_) ++hold_ticks_;
  const Eigen::Vector3d target = cmd ? cmd->position : hold_at_;
  const double dt = 1.0 / config_.rate_hz;
  const Eigen::Vector3d f = controller_.update(target, tool.position, tool.velocity, dt);
  max_actuation_n_ = std::max(max_actuation_n_, f.norm());
  saturated_ticks_ += controller_.saturated() ? 1 : 0;
  world_.step(f);
  const ToolState& after = world_.tool();
  track_handover(after.position);
  tool_.store({{after.position.x(), after.position.y(), after.position.z()},
               {after.contact_force.x(), after.contact_force.y(), after.contact_force.z()},
               after.contact_id});
  if (after.contact_id >= 0) contact_force_mn_.record(static_cast<std::int64_t>(after.contact_force.norm() * 1e3));
  else if (cmd) tracking_error_um_.record(static_cast<std::int64_t>((after.position - cmd->position).norm() * 1e6));
  estimate_tick(now_ns, dt);
  if (++ticks_ % static_cast<std::uint64_t>(config_.publish_every) == 0) publish(now_ns, cmd);
}

void Slave::take_commands(Nanos now_ns) {
  if (const std::uint64_t losses = commands_->liveliness_losses(); losses != seen_liveliness_losses_) {
    seen_liveliness_losses_ = losses;
    if (commands_->last_lost_writer() == gate_.owner()) {  // see the header: ownership starts afresh
      commands_ = participant_.make_reader<mmt::msg::OperatorState>(dds::topic::kOperator,
                                                                    dds::profile::kOperatorReader);
      seen_liveliness_losses_ = 0;  // the new reader counts afresh
      ++reader_restarts_;
    }
  }
  mmt::msg::OperatorState s;
  WriterId from;
  while (commands_->take(s, &from)) gate_.offer(s, from, now_ns);
}

// The tool's largest move over kJumpWindow ticks, from the start of a hold through a hand-over's catch-up.
void Slave::track_handover(const Eigen::Vector3d& tool_position) {
  Eigen::Vector3d& oldest = recent_tool_[ticks_ % kJumpWindow];
  if (holding_ || catching_up_) window_jump_m_ = std::max(window_jump_m_, (tool_position - oldest).norm());
  oldest = tool_position;
  if (catching_up_ && !holding_ && controller_.lag_m() < 0.0005) {
    catching_up_ = false;
    controller_.cap_speed(0.0);
    max_handover_jump_m_ = std::max(max_handover_jump_m_, window_jump_m_);
  }
}

// Every box's observer sees every tick (its filters run on), but only the touched box learns.
void Slave::estimate_tick(Nanos now_ns, double dt) {
  if (start_ns_ == 0) start_ns_ = now_ns;
  const ToolState& tool = world_.tool();
  for (std::size_t i = 0; i < observers_.size(); ++i) {
    const Nanos moving = moving_ns_[i].load(std::memory_order_relaxed);
    const double age = moving > 0 ? to_seconds(now_ns - moving) : -1.0;
    const bool touching = tool.contact_id == static_cast<int>(world_.box_id(static_cast<int>(i)));
    PushObserver& o = observers_[i];
    if (!o.update(tool.contact_force, tool.velocity, controller_.reference_velocity(), touching, age, dt)) continue;
    SlaveEstimate e{o.estimator().estimate(), o.sliding_s(), converged_s_[i]};
    const double enough = DeadbandConfig{}.min_confidence;
    if (e.converged_after_s < 0.0 && e.parameters.friction_confidence >= enough && e.parameters.mass_confidence >= enough)
      e.converged_after_s = converged_s_[i] = to_seconds(now_ns - start_ns_);
    estimates_[i].store(e);
    if (estimation_log_.enabled())
      estimation_log_.row("%lld,%u,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f", static_cast<long long>(now_ns),
                          world_.box_id(static_cast<int>(i)), o.last_push_n(), o.last_accel_m_s2(),
                          o.last_instrument_m_s2(), o.last_down_n(),
                          e.parameters.friction, e.parameters.mass_kg, e.parameters.friction_confidence,
                          e.parameters.mass_confidence);
  }
}

void Slave::publish(Nanos now_ns, const std::optional<Command>& cmd) {
  const ToolState& tool = world_.tool();
  mmt::msg::SlaveState s;
  s.seq(published_ + 1);
  s.stamp_ns(now_ns);
  s.command_seq(cmd ? cmd->seq : 0);
  s.holding(!cmd);
  s.commanded_position(dds::to_wire(cmd ? cmd->position : hold_at_));
  s.tool_position(dds::to_wire(tool.position));
  s.contact_force(dds::to_wire(tool.contact_force));
  s.contact_object_id(tool.contact_id);
  s.following_writer(gate_.owner());
  s.handovers(static_cast<std::uint32_t>(gate_.handovers()));
  if (states_->write(s)) ++published_;
  if (log_.enabled()) {
    const Eigen::Vector3d c = cmd ? cmd->position : hold_at_;
    log_.row("%lld,%llu,%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.4f,%.4f,%.4f,%d", static_cast<long long>(now_ns),
             static_cast<unsigned long long>(s.command_seq()), cmd ? 0 : 1, c.x(), c.y(), c.z(), tool.position.x(),
             tool.position.y(), tool.position.z(), tool.contact_force.x(), tool.contact_force.y(),
             tool.contact_force.z(), tool.contact_id);
  }
}

nlohmann::json Slave::summary() const {
  nlohmann::json j = {{"commands_received", gate_.accepted() + gate_.rejected() + gate_.settling()},
                      {"commands_accepted", gate_.accepted()},
                      {"commands_rejected", gate_.rejected()},
                      {"commands_invalid", gate_.invalid()},
                      {"commands_not_owner", gate_.not_owner()},
                      {"commands_settling", gate_.settling()},
                      {"following", dds::to_string(gate_.owner())},
                      {"handovers", gate_.handovers()},
                      {"operator_reader_restarts", reader_restarts_},
                      {"handover_gap_s", max_handover_gap_s_},
                      {"handover_tool_jump_mm", max_handover_jump_m_ * 1e3},
                      {"commands_out_of_order", gate_.out_of_order()},
                      {"commands_out_of_workspace", gate_.out_of_workspace()},
                      {"holds", holds_},
                      {"hold_ticks", hold_ticks_},
                      {"ticks", ticks_},
                      {"states_published", published_},
                      {"stiffness_n_per_m", config_.impedance.stiffness_n_per_m},
                      {"damping_n_s_per_m", controller_.damping()},
                      {"max_force_n", config_.impedance.max_force_n},
                      {"max_actuation_n", max_actuation_n_},
                      {"saturated_ticks", saturated_ticks_}};
  j["contact_force_n"] = stats_json(contact_force_mn_, 1e-3);
  j["tracking_error_mm"] = stats_json(tracking_error_um_, 1e-3);
  return j;
}

}  // namespace mmt::controlled
