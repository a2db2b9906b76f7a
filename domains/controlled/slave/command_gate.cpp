#include "domains/controlled/slave/command_gate.hpp"

#include "common/dds/convert.hpp"
#include "common/dds/validate.hpp"

namespace mmt::controlled {

CommandGate::Verdict CommandGate::offer(const mmt::msg::OperatorState& s, const WriterId& writer, Nanos now_ns) {
  if (dds::check(s) != nullptr) {
    ++invalid_;
    return Verdict::kInvalid;
  }
  const bool other = last_ && writer != last_->writer;
  if (other && now_ns - last_->received_ns <= timeout_ns_) {  // the followed writer is still live
    ++not_owner_;
    return Verdict::kNotOwner;
  }
  if (!last_ || other) {  // none followed: settle on one writer first
    if (writer != candidate_) {
      candidate_ = writer;
      candidate_ns_ = now_ns;
    }
    if (now_ns - candidate_ns_ < (last_ ? settle_ns_ : start_settle_ns_)) {
      ++settling_;
      return Verdict::kSettling;
    }
  }
  if (last_ && !other && s.seq() <= last_->seq) {
    ++out_of_order_;
    return Verdict::kOutOfOrder;
  }
  const Eigen::Vector3d p = dds::from_wire(s.device_position());
  if (!workspace_.contains(p)) {
    ++out_of_workspace_;
    return Verdict::kOutOfWorkspace;
  }
  if (other) {
    ++handovers_;
    last_handover_ = {last_->writer, writer, last_->received_ns, now_ns};
  }
  last_ = Command{p, dds::from_wire(s.force()), s.seq(), now_ns, writer};
  candidate_ = {};
  owner_ = writer;
  ++accepted_;
  return Verdict::kAccepted;
}

std::optional<Command> CommandGate::current(Nanos now_ns) const {
  if (!last_ || now_ns - last_->received_ns > timeout_ns_) return std::nullopt;
  return last_;
}

}  // namespace mmt::controlled
