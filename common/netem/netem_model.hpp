#pragma once
// NetemModel: the fate of each received packet under a NetemSpec — dropped, delivered once or twice, and when.
// Pure and clock-free: the caller passes the arrival time, so tests run 10⁴ packets in simulated time.
//
// Per packet, in this order (as Linux netem): loss, duplication, then the due time
//   t_tx  = max(now, link_free) + 8·bytes / rate      (only with a rate; link_free = t_tx)
//   due   = t_tx + max(0, D + σ·z)                     z: unit-variance jitter draw, σ = J/√3 (uniform) or J
//   due   = max(due, last_due)                         in order unless reordering is asked for
// A reordered packet (probability `reorder`) skips the delay line: due = t_tx, as tc's `reorder` sends it at once.
// Correlations are lag-1: jitter is an AR(1) process z_k = ρ·z_{k−1} + √(1−ρ²)·e_k (keeps σ, unlike Linux's
// mixing), and loss is a two-state Markov chain whose stationary loss rate stays `loss`.
// An outage (mmt's addition) drops every packet arriving in [start + AT, start + AT + DURATION); the loss chain
// and the jitter process are left as they were, so the link comes back as it went.
// Determinism: a std::mt19937 seeded from the spec draws exactly kDrawsPerPacket numbers per packet, so packet N's
// fate depends only on the seed and N (identical drops for identical seeds, whatever the timing).
#include <cstddef>
#include <cstdint>
#include <random>

#include "common/netem/netem_spec.hpp"

namespace mmt::netem {

struct PacketFate {
  int copies = 1;    //!< 0 = dropped, 1, or 2 when duplicated (both copies are due at due_ns)
  Nanos due_ns = 0;  //!< when to deliver, on the caller's clock (>= the arrival time)
  bool reordered = false;
  bool outage = false;  //!< dropped because it arrived during the spec's outage
};

struct NetemCounts {
  std::uint64_t packets = 0;
  std::uint64_t dropped = 0;
  std::uint64_t duplicated = 0;
  std::uint64_t reordered = 0;
  std::uint64_t outage_dropped = 0;  //!< of `dropped`: those that arrived during the outage
};

class NetemModel {
 public:
  static constexpr int kDrawsPerPacket = 5;

  //! `start_ns`: the emulator's creation on the caller's clock (the spec's outage is timed from it).
  explicit NetemModel(const NetemSpec& spec, Nanos start_ns = 0);

  //! Decides the next packet, arriving at `now_ns` with `bytes` bytes.
  PacketFate next(Nanos now_ns, std::size_t bytes);
  const NetemCounts& counts() const { return counts_; }
  const NetemSpec& spec() const { return spec_; }

 private:
  double uniform();  // in (0, 1), one generator call
  double jitter_draw(double u1, double u2) const;

  NetemSpec spec_;
  Nanos start_ns_;
  double sigma_ns_;
  std::mt19937 rng_;
  double last_z_ = 0.0;
  bool last_lost_ = false;
  Nanos last_due_ = 0;
  Nanos link_free_ = 0;
  NetemCounts counts_;
};

}  // namespace mmt::netem
