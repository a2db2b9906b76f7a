#pragma once
// CommandGate: which operator command the slave executes. mmt/operator is exclusively owned (QoS profiles): DDS
// hands the slave only the strongest live writer's samples, and each carries its writer's GUID. Every sample is
// checked (dds::check), then
//   owned    a writer other than the one followed is taken on only once the followed one has been silent for
//            `timeout_s` (the slave held still meanwhile): a hand-over, never an interleaving of two stations,
//            and a stray sample of another writer moves nothing and blocks nothing. With none followed a writer
//            is taken on once its samples came alone for a while: DDS may hand over the first matched writer's
//            samples before it matched a stronger one. At start that is `start_settle_s` (the slave's reader
//            matches the stations one by one as discovery runs: a 30 ms settle followed a standby first in
//            most runs of three stations, then handed over to the primary); after a lapse `settle_s`, short, as
//            it adds to the hand-over's gap;
//   ordered  per writer: its seq must be newer than the last accepted one of the same writer (a replayed or
//            overtaken command is refused; another writer's seq, however large, changes nothing);
//   bounded  its position must lie in the slave's workspace.
// current() is the latest accepted command, or nothing — hold still — before the first one or when none arrived
// for `timeout_s` (the link or the master stopped). Age is measured from arrival on this host's clock: the
// master's stamps come from another clock, and the one-way delay is what MMT exists to tolerate.
// Pure computation: the caller passes the time.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>

#include "common/time.hpp"
#include "mmt_types.h"

namespace mmt::controlled {

struct Workspace {
  Eigen::Vector3d min_m{-0.5, -0.5, 0.0};  //!< environment frame, m
  Eigen::Vector3d max_m{0.5, 0.5, 0.5};
  bool contains(const Eigen::Vector3d& p) const {
    return (p.array() >= min_m.array()).all() && (p.array() <= max_m.array()).all();
  }
};

//! A writer's GUID (dds::EndpointId's layout; all zero: none).
using WriterId = std::array<std::uint8_t, 16>;

struct Command {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  //!< commanded tool position, environment frame, m
  Eigen::Vector3d felt_force = Eigen::Vector3d::Zero();  //!< what the operator felt with it, N
  std::uint64_t seq = 0;
  Nanos received_ns = 0;
  WriterId writer{};
};

//! The latest change of command from one writer to another.
struct Handover {
  WriterId from{}, to{};
  Nanos last_from_ns = 0;  //!< arrival of the previous writer's last accepted command
  Nanos first_to_ns = 0;   //!< arrival of the new writer's first accepted command
};

class CommandGate {
 public:
  enum class Verdict { kAccepted, kSettling, kInvalid, kNotOwner, kOutOfOrder, kOutOfWorkspace };

  CommandGate(const Workspace& workspace, double timeout_s, double settle_s = 0.03, double start_settle_s = 0.3)
      : workspace_(workspace),
        timeout_ns_(from_seconds(timeout_s)),
        settle_ns_(from_seconds(settle_s)),
        start_settle_ns_(from_seconds(start_settle_s)) {}

  Verdict offer(const mmt::msg::OperatorState& s, const WriterId& writer, Nanos now_ns);
  //! The command to execute at `now_ns`, or nothing: hold still.
  std::optional<Command> current(Nanos now_ns) const;

  //! The writer followed now (or last; all zero before the first accepted command).
  const WriterId& owner() const { return owner_; }
  //! Times command passed from one writer to another; the latest such change.
  std::uint64_t handovers() const { return handovers_; }
  const Handover& last_handover() const { return last_handover_; }

  std::uint64_t accepted() const { return accepted_; }
  std::uint64_t invalid() const { return invalid_; }
  std::uint64_t not_owner() const { return not_owner_; }
  //! Samples of a writer not yet followed while it settled (not refused: they simply wait).
  std::uint64_t settling() const { return settling_; }
  std::uint64_t out_of_order() const { return out_of_order_; }
  std::uint64_t out_of_workspace() const { return out_of_workspace_; }
  std::uint64_t rejected() const { return invalid_ + not_owner_ + out_of_order_ + out_of_workspace_; }

 private:
  Workspace workspace_;
  Nanos timeout_ns_, settle_ns_, start_settle_ns_;
  WriterId candidate_{};      // with none followed: the writer whose samples have come alone since candidate_ns_
  Nanos candidate_ns_ = 0;
  std::optional<Command> last_;
  WriterId owner_{};
  Handover last_handover_;
  std::uint64_t handovers_ = 0;
  std::uint64_t accepted_ = 0, invalid_ = 0, not_owner_ = 0, settling_ = 0, out_of_order_ = 0, out_of_workspace_ = 0;
};

}  // namespace mmt::controlled
