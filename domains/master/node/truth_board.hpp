#pragma once
// Ground truth for evaluation only (mmt-master --evaluate): the network thread stores the latest truth per
// mailbox slot, the telemetry thread and the view read it to measure and draw the model error. The haptic loop,
// the model and the proxy never see this type, so no estimate can lean on the truth.
#include <array>

#include "common/lockfree.hpp"
#include "domains/master/model/model_mailbox.hpp"

namespace mmt::master {

class TruthBoard {
 public:
  SeqLock<PoseSample>& slot(int s) { return truth_[static_cast<std::size_t>(s)]; }
  const SeqLock<PoseSample>& slot(int s) const { return truth_[static_cast<std::size_t>(s)]; }

 private:
  std::array<SeqLock<PoseSample>, ModelMailbox::kMaxObjects> truth_;
};

}  // namespace mmt::master
