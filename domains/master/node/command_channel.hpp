#pragma once
// CommandChannel: the operator's commands to the slave, and who commands it. Telemetry thread only.
//   out      each new haptic sample goes out on mmt/operator (none with --observe), with this station's ownership
//            strength: --operator-strength, then its start time (earlier higher), since DDS breaks a tie of
//            strengths by GUID and would let an equal station that joins take over;
//   command  from mmt/slave: whether the slave follows this station's writer (or no slave is there: a master alone
//            commands its model); the haptic loop and the device are told (a simulated operator waits), and
//            pushing in the local model is on only while a slave follows this station;
//   delay    half the round trip of a command (sent, then echoed by the slave state that executes it), smoothed:
//            the model's lead over the remote world while the operator pushes (physics_world.hpp).
#include <array>
#include <cstdint>
#include <memory>

#include "common/dds/participant.hpp"
#include "common/time.hpp"
#include "domains/master/model/haptic_loop.hpp"
#include "domains/master/node/master_node.hpp"
#include "domains/master/node/network_input.hpp"

namespace mmt::master {

class CommandChannel {
 public:
  CommandChannel(const MasterConfig& c, dds::Participant& participant, HapticLoop& loop);

  //! Sends the newest haptic sample as the operator's command (nothing for an observer).
  void send(const TelemetrySample& t);
  //! A slave state: whom it follows; true when it executed this station's commands (pair it for transparency).
  bool on_slave_state(const SlaveSample& s);
  //! Once per telemetry period: who commands now (`slave_present`: an mmt/slave writer is matched).
  void update(bool slave_present);

  bool in_command() const { return in_command_; }
  std::uint64_t published() const { return published_; }
  std::uint64_t command_changes() const { return command_changes_; }
  double commanded_s() const { return commanded_s_; }       //!< how long a slave followed this station, s
  double command_delay_s() const { return command_delay_s_; }
  const dds::EndpointId& writer_id() const { return writer_id_; }

 private:
  const MasterConfig& c_;
  HapticLoop& loop_;
  std::unique_ptr<dds::Writer<mmt::msg::OperatorState>> writer_;  // none with --observe
  const dds::EndpointId writer_id_;
  dds::EndpointId followed_{};  // the writer the slave said it follows, latest
  bool in_command_ = true, push_enabled_ = false;
  bool waiting_ = false;  // the slave follows no writer yet (see update)
  std::uint64_t published_ = 0, command_changes_ = 0;
  double commanded_s_ = 0.0, command_delay_s_ = 0.0;
  struct Sent {
    std::uint64_t seq = 0;
    Nanos ns = 0;
  };
  std::array<Sent, 4096> sent_{};  // when each command went out (by seq), for the round trip
};

}  // namespace mmt::master
