#include "domains/master/node/command_channel.hpp"

#include "common/dds/convert.hpp"
#include "common/dds/names.hpp"
#include "common/log.hpp"

namespace mmt::master {
namespace {

// 2^21 s of start times: 24 days before they wrap.
std::uint32_t wire_strength(int strength, Nanos wall_start_ns) {
  constexpr unsigned kTieBits = 21;
  constexpr std::uint64_t kTies = std::uint64_t{1} << kTieBits;
  const std::uint64_t started = static_cast<std::uint64_t>(wall_start_ns / kNanosPerSecond) % kTies;
  return static_cast<std::uint32_t>((static_cast<std::uint64_t>(strength) << kTieBits) | (kTies - 1 - started));
}

}  // namespace

CommandChannel::CommandChannel(const MasterConfig& c, dds::Participant& participant, HapticLoop& loop)
    : c_(c), loop_(loop),
      writer_(c.observe ? nullptr
                        : participant.make_writer<mmt::msg::OperatorState>(
                              dds::topic::kOperator, dds::profile::kOperatorWriter,
                              static_cast<int>(wire_strength(c.operator_strength, wall_now_ns())))),
      writer_id_(writer_ ? writer_->id() : dds::EndpointId{}) {}

void CommandChannel::send(const TelemetrySample& t) {
  if (!writer_) return;
  mmt::msg::OperatorState s;
  s.seq(t.tick);
  s.stamp_ns(t.stamp_ns);
  s.device_position(dds::to_wire(Eigen::Vector3d(t.device.data())));
  s.proxy_position(dds::to_wire(Eigen::Vector3d(t.proxy.data())));
  s.force(dds::to_wire(Eigen::Vector3d(t.force.data())));
  s.contact_object_id(t.contact_id);
  s.buttons(t.buttons);
  if (writer_->write(s)) ++published_;
  sent_[s.seq() % sent_.size()] = {s.seq(), mono_now_ns()};
}

bool CommandChannel::on_slave_state(const SlaveSample& s) {
  followed_ = s.following_writer;
  if (!writer_ || followed_ != writer_id_) return false;
  const Sent& k = sent_[s.command_seq % sent_.size()];
  if (s.command_seq != 0 && k.seq == s.command_seq) {
    const double half_rtt = 0.5 * to_seconds(mono_now_ns() - k.ns);
    command_delay_s_ = command_delay_s_ > 0.0 ? 0.95 * command_delay_s_ + 0.05 * half_rtt : half_rtt;
    loop_.set_command_delay(command_delay_s_);
  }
  return true;
}

// Pushing in the local model (PushMode::kWithSlave) follows command while a slave is there, and stops once the
// slave is gone: nothing remote would follow a push, and the model would run away from the scene it mirrors
// (the push script went on 6 mm in the local model after the controlled side had stopped).
void CommandChannel::update(bool slave_present) {
  const bool followed = writer_ && slave_present && followed_ == writer_id_;
  if (followed) commanded_s_ += 1.0 / c_.telemetry_rate_hz;
  const bool now = writer_ && (!slave_present || followed);
  // A slave that follows no writer yet (its first states) pauses this station, but no other station commands it:
  // with one station that said "another station commands the slave" and counted two changes. Such a wait is no
  // change of command; another station's being followed after it is.
  const bool waiting = slave_present && !now && followed_ == dds::EndpointId{};
  if (now != in_command_) {
    in_command_ = now;
    loop_.set_in_command(now);
    if (!waiting && !(now && waiting_)) ++command_changes_;
    if (slave_present && !waiting) log::info(now ? "the slave follows this station's commands" : "another station commands the slave");
  } else if (!now && waiting_ && slave_present && followed_ != dds::EndpointId{}) {  // after the wait, another
    ++command_changes_;
    log::info("another station commands the slave");
  }
  waiting_ = waiting;
  const bool pushable = followed;
  if (c_.push == PushMode::kWithSlave && pushable != push_enabled_) {
    loop_.request_pushable(pushable);
    push_enabled_ = pushable;
    log::info(pushable ? "a slave is executing the operator's commands: pushing in the local model is on"
                       : "no slave executes the operator's commands: pushing in the local model is off");
  }
}

}  // namespace mmt::master
