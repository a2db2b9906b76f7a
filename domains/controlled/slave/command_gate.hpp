#pragma once
// CommandGate: which operator command the slave executes. Every mmt/operator sample is checked (dds::check),
// then ordered (its seq must be newer than the last accepted one: a replayed or overtaken command is refused)
// and bounded (its position must lie in the slave's workspace). current() is the latest accepted command, or
// nothing — hold still — before the first one or when none arrived for `timeout_s` (the link or the master
// stopped). Age is measured from arrival on this host's clock: the master's stamps come from another clock, and
// the one-way delay is what MMT exists to tolerate, so it must not turn every command stale.
// Pure computation: the caller passes the time.
#include <Eigen/Core>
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

struct Command {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  //!< commanded tool position, environment frame, m
  Eigen::Vector3d felt_force = Eigen::Vector3d::Zero();  //!< what the operator felt with it, N
  std::uint64_t seq = 0;
  Nanos received_ns = 0;
};

class CommandGate {
 public:
  enum class Verdict { kAccepted, kInvalid, kOutOfOrder, kOutOfWorkspace };

  CommandGate(const Workspace& workspace, double timeout_s) : workspace_(workspace), timeout_ns_(from_seconds(timeout_s)) {}

  Verdict offer(const mmt::msg::OperatorState& s, Nanos now_ns);
  //! The command to execute at `now_ns`, or nothing: hold still.
  std::optional<Command> current(Nanos now_ns) const;

  std::uint64_t accepted() const { return accepted_; }
  std::uint64_t invalid() const { return invalid_; }
  std::uint64_t out_of_order() const { return out_of_order_; }
  std::uint64_t out_of_workspace() const { return out_of_workspace_; }
  std::uint64_t rejected() const { return invalid_ + out_of_order_ + out_of_workspace_; }

 private:
  Workspace workspace_;
  Nanos timeout_ns_;
  std::optional<Command> last_;
  std::uint64_t accepted_ = 0, invalid_ = 0, out_of_order_ = 0, out_of_workspace_ = 0;
};

}  // namespace mmt::controlled
