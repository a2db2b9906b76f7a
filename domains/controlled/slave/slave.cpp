#include "domains/controlled/slave/slave.hpp"

#include <algorithm>
#include <thread>

#include "common/dds/convert.hpp"
#include "common/dds/names.hpp"
#include "common/realtime_loop.hpp"
#include "common/summary.hpp"
#include "common/thread.hpp"

namespace mmt::controlled {
namespace {
Eigen::Vector3d vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
}  // namespace

Slave::Slave(const SlaveConfig& config, Plant& plant, dds::Participant& participant)
    : participant_(participant), control_(config, plant, channels_),
      commands_(participant.make_reader<mmt::msg::OperatorState>(dds::topic::kOperator, dds::profile::kOperatorReader)),
      ready_(std::make_unique<dds::ReadySet>()),
      states_(participant.make_writer<mmt::msg::SlaveState>(dds::topic::kSlave, dds::profile::kSlaveWriter)),
      log_(config.log_dir, "slave",
           "stamp_ns,command_seq,holding,command_x,command_y,command_z,tool_x,tool_y,tool_z,force_x,force_y,force_z,"
           "contact_id"),
      estimation_log_(config.estimation ? config.log_dir : std::string(), "estimation",
                      "stamp_ns,object_id,push_n,accel_m_s2,reference_accel_m_s2,down_n,friction,mass_kg,friction_confidence,"
                      "mass_confidence") {
  ready_->attach(*commands_);
}

Slave::~Slave() {
  ready_.reset();  // detaches the reader's condition before the reader goes
}

void Slave::run(const std::atomic<bool>& stop) {
  control_done_.store(false);
  std::thread io;
  try {
    io = std::thread([this, &stop] { run_io(stop); });
    MonotonicClock clock;
    realtime_ = run_realtime("mmt-slave", clock, wall_now_ns() - clock.now_ns(), control_.config().rate_hz,
                             control_.config().rt_priority, stop, [this](Nanos stamp) {
                               control_.tick(stamp);
                               return !io_failed_.load(std::memory_order_acquire);
                             });
    if (!realtime_.fault.empty()) error_ = "slave: " + realtime_.fault;
  } catch (const std::exception& e) {
    error_ = std::string("slave: ") + e.what();
  }
  control_done_.store(true, std::memory_order_release);
  if (io.joinable()) io.join();
  if (error_.empty() && io_failed_.load(std::memory_order_acquire)) error_ = io_error_;
}

// The I/O thread: until the control stopped, then once more, so every state it handed out is written.
void Slave::run_io(const std::atomic<bool>& stop) {
  set_thread_name("mmt-slave-io");
  try {
    while (!stop.load() && !control_done_.load(std::memory_order_acquire)) {
      ready_->wait(kIoPeriodS);
      restart_reader_if_owner_lapsed();
      take_commands();
      drain_outputs();
      state_readers_ = std::max(state_readers_, states_->matched());
    }
    while (!control_done_.load(std::memory_order_acquire)) std::this_thread::yield();
    drain_outputs();
  } catch (const std::exception& e) {
    io_error_ = std::string("slave I/O: ") + e.what();
    io_failed_.store(true, std::memory_order_release);
  }
}

// See the header: when the followed writer's liveliness lapsed, ownership starts afresh with a new reader.
void Slave::restart_reader_if_owner_lapsed() {
  const std::uint64_t losses = commands_->liveliness_losses();
  if (losses == seen_liveliness_losses_) return;
  seen_liveliness_losses_ = losses;
  if (commands_->last_lost_writer() != channels_.owner.load().value_or(WriterId{})) return;
  ready_.reset();  // detach the old reader's condition before the reader goes
  commands_ = participant_.make_reader<mmt::msg::OperatorState>(dds::topic::kOperator, dds::profile::kOperatorReader);
  ready_ = std::make_unique<dds::ReadySet>();
  ready_->attach(*commands_);
  seen_liveliness_losses_ = 0;  // the new reader counts afresh
  ++reader_restarts_;
}

void Slave::take_commands() {
  CommandSample c;
  while (commands_->take(c.state, &c.writer))
    if (!channels_.commands.push(c)) channels_.commands_dropped.fetch_add(1, std::memory_order_relaxed);
}

// Every state the control handed out goes on mmt/slave and into slave.csv; every estimation sample into its CSV.
void Slave::drain_outputs() {
  while (const std::optional<StateSample> st = channels_.states.pop()) {
    mmt::msg::SlaveState s;
    s.seq(published_ + 1);
    s.stamp_ns(st->stamp_ns);
    s.command_seq(st->command_seq);
    s.holding(st->holding);
    s.commanded_position(dds::to_wire(vec(st->commanded)));
    s.tool_position(dds::to_wire(vec(st->tool)));
    s.contact_force(dds::to_wire(vec(st->contact_force)));
    s.contact_object_id(st->contact_id);
    s.following_writer(st->following);
    s.handovers(st->handovers);
    if (states_->write(s)) ++published_;
    if (log_.enabled())
      log_.row("%lld,%llu,%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.4f,%.4f,%.4f,%d", static_cast<long long>(st->stamp_ns),
               static_cast<unsigned long long>(st->command_seq), st->holding ? 1 : 0, st->commanded[0],
               st->commanded[1], st->commanded[2], st->tool[0], st->tool[1], st->tool[2], st->contact_force[0],
               st->contact_force[1], st->contact_force[2], st->contact_id);
  }
  while (const std::optional<EstimationSample> e = channels_.estimation.pop()) {
    if (!estimation_log_.enabled()) continue;
    const ParameterEstimate& p = e->parameters;
    estimation_log_.row("%lld,%u,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f", static_cast<long long>(e->stamp_ns),
                        e->object_id, e->push_n, e->accel_m_s2, e->reference_accel_m_s2, e->down_n, p.friction,
                        p.mass_kg, p.friction_confidence, p.mass_confidence);
  }
}

nlohmann::json Slave::summary() const {
  const CommandGate& gate = control_.gate();
  const SlaveControl::Stats& st = control_.stats();
  const SlaveConfig& config = control_.config();
  nlohmann::json j = {{"commands_received", gate.accepted() + gate.rejected() + gate.settling()},
                      {"commands_accepted", gate.accepted()},
                      {"commands_rejected", gate.rejected()},
                      {"commands_invalid", gate.invalid()},
                      {"commands_not_owner", gate.not_owner()},
                      {"commands_settling", gate.settling()},
                      {"following", dds::to_string(gate.owner())},
                      {"handovers", gate.handovers()},
                      {"operator_reader_restarts", reader_restarts_},
                      {"handover_gap_s", st.max_handover_gap_s},
                      {"handover_tool_jump_mm", st.max_handover_jump_m * 1e3},
                      {"commands_out_of_order", gate.out_of_order()},
                      {"commands_out_of_workspace", gate.out_of_workspace()},
                      {"holds", st.holds},
                      {"hold_ticks", st.hold_ticks},
                      {"ticks", st.ticks},
                      {"states_published", published_},
                      {"state_readers", state_readers_},
                      {"handoff_dropped", channels_.commands_dropped.load() + channels_.states_dropped.load() +
                                              channels_.estimation_dropped.load()},
                      {"stiffness_n_per_m", config.impedance.stiffness_n_per_m},
                      {"damping_n_s_per_m", control_.controller().damping()},
                      {"max_force_n", config.impedance.max_force_n},
                      {"max_actuation_n", st.max_actuation_n},
                      {"saturated_ticks", st.saturated_ticks}};
  j.update(realtime_json(realtime_));  // rate, period error, overruns, scheduling: the master's keys
  j["contact_force_n"] = stats_json(control_.contact_force_mn(), 1e-3);
  j["tracking_error_mm"] = stats_json(control_.tracking_error_um(), 1e-3);
  return j;
}

}  // namespace mmt::controlled
