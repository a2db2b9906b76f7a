#pragma once
// NetemSpec: the emulated link of one receiving participant, written in tc-netem syntax (`--netem SPEC`):
//   delay TIME [JITTER [CORR%]] [distribution normal|pareto]   TIME: 50ms, 1.5s, 200us (a unit is required)
//   loss P% [CORR%]      duplicate P%      reorder P%      rate RATE (bit, kbit, mbit, gbit, bps, kbps, mbps, gbps)
//   seed N               (mmt's addition: the emulator's seed, default 1)
//   outage AT DURATION   (mmt's addition: everything this node receives is dropped from AT after its start, for
//                         DURATION — a link that goes down mid-session and comes back; tc has no equivalent)
// Keywords may come in any order, each at most once. Without a distribution, jitter is uniform over
// [D − J, D + J] as in Linux netem; with `normal` or `pareto`, J is the standard deviation. Parsing validates
// everything once; a bad token throws ConfigError naming it.
#include <cstdint>
#include <string>
#include <string_view>

#include "common/time.hpp"

namespace mmt::netem {

enum class Distribution { kUniform, kNormal, kPareto };

struct NetemSpec {
  Nanos delay_ns = 0;                            //!< mean one-way delay, ns (>= 0)
  Nanos jitter_ns = 0;                           //!< uniform half-width, or σ for normal/pareto, ns (>= 0)
  double delay_correlation = 0.0;                //!< lag-1 correlation of successive jitter draws, [0, 1)
  Distribution distribution = Distribution::kUniform;
  double loss = 0.0;                             //!< drop probability, [0, 1]
  double loss_correlation = 0.0;                 //!< lag-1 correlation of successive drops, [0, 1)
  double duplicate = 0.0;                        //!< probability of delivering a packet twice, [0, 1]
  double reorder = 0.0;                          //!< probability of sending a packet at once, ahead of the delay line
  double rate_bps = 0.0;                         //!< link rate, bit/s; 0 = unlimited
  std::uint64_t seed = 1;                        //!< seeds the per-packet decisions
  Nanos outage_at_ns = 0;                        //!< outage start, from the emulator's creation, ns
  Nanos outage_ns = 0;                           //!< outage length, ns; 0 = no outage

  //! Packets may overtake each other only when reordering is asked for, as the issue and tc's `reorder` want.
  bool in_order() const { return reorder == 0.0; }
  //! The spec back in tc-netem syntax (parse(describe()) gives the same spec).
  std::string describe() const;
};

//! Parses a tc-netem spec; throws ConfigError naming the bad token and the expected form.
NetemSpec parse_netem_spec(std::string_view text);

}  // namespace mmt::netem
