#pragma once
// Ordering and time-stamp gate for poses from the network (the node's network thread; never the haptic tick,
// which is why it lives with the node and may use a hash map): a pose
// reaches the model only when its capture stamp is plausible (positive, at most kMaxFutureNs ahead of this
// clock, at most kMaxAgeNs old) and it is newer than the last accepted pose of its object: a repeated sample (its
// frame_seq with no newer stamp: a duplicate) or an older capture stamp (overtaken, out of order) is rejected. A
// frame_seq that goes back, or comes again, with a newer stamp is a restarted publisher (its counter starts
// again; a node killed after its first frames and started again repeats their numbers): accepted, and counted.
#include <cstdint>
#include <unordered_map>

namespace mmt::master {

class PoseGate {
 public:
  //! Clocks of the two hosts may differ a little; more than this ahead of ours is absurd.
  static constexpr std::int64_t kMaxFutureNs = 1'000'000'000;
  //! Older than this (capture to arrival) is absurd for teleoperation, even over the longest emulated delay.
  static constexpr std::int64_t kMaxAgeNs = 30'000'000'000;

  enum class Verdict { kAccept, kRestart, kDuplicate, kOutOfOrder, kBadStamp };

  //! Judges one pose of `object_id`; updates the object's last accepted (seq, stamp) when accepted.
  Verdict check(std::uint32_t object_id, std::uint64_t seq, std::int64_t capture_ns, std::int64_t now_ns) {
    if (capture_ns <= 0 || capture_ns > now_ns + kMaxFutureNs || now_ns - capture_ns > kMaxAgeNs)
      return Verdict::kBadStamp;
    auto it = last_.find(object_id);
    if (it == last_.end()) {
      last_.emplace(object_id, Last{seq, capture_ns});
      return Verdict::kAccept;
    }
    Last& l = it->second;
    if (capture_ns <= l.capture_ns) return seq == l.seq ? Verdict::kDuplicate : Verdict::kOutOfOrder;
    const Verdict v = seq > l.seq ? Verdict::kAccept : Verdict::kRestart;
    l = Last{seq, capture_ns};
    return v;
  }

 private:
  struct Last {
    std::uint64_t seq;
    std::int64_t capture_ns;
  };
  std::unordered_map<std::uint32_t, Last> last_;
};

}  // namespace mmt::master
