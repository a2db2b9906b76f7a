#include "domains/controlled/slave/command_gate.hpp"

#include "common/dds/convert.hpp"
#include "common/dds/validate.hpp"

namespace mmt::controlled {

CommandGate::Verdict CommandGate::offer(const mmt::msg::OperatorState& s, Nanos now_ns) {
  if (dds::check(s) != nullptr) {
    ++invalid_;
    return Verdict::kInvalid;
  }
  if (last_ && s.seq() <= last_->seq) {
    ++out_of_order_;
    return Verdict::kOutOfOrder;
  }
  const Eigen::Vector3d p = dds::from_wire(s.device_position());
  if (!workspace_.contains(p)) {
    ++out_of_workspace_;
    return Verdict::kOutOfWorkspace;
  }
  last_ = Command{p, dds::from_wire(s.force()), s.seq(), now_ns};
  ++accepted_;
  return Verdict::kAccepted;
}

std::optional<Command> CommandGate::current(Nanos now_ns) const {
  if (!last_ || now_ns - last_->received_ns > timeout_ns_) return std::nullopt;
  return last_;
}

}  // namespace mmt::controlled
