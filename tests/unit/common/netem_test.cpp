// The network emulator's spec parser and its per-packet model, on simulated time: delay, jitter and loss
// fidelity over 10⁴ packets, order, duplication, rate, and seeded determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "common/error.hpp"
#include "common/netem/netem_model.hpp"
#include "common/netem/netem_spec.hpp"

namespace mmt::netem {
namespace {

constexpr int kPackets = 10'000;
constexpr Nanos kMs = 1'000'000;

struct Trace {
  std::vector<double> delays_ms;  // of delivered packets, in arrival order
  std::vector<bool> dropped;
  std::vector<Nanos> due;
  NetemCounts counts;
};

// Feeds kPackets packets of 200 B, one every `spacing`, and records each fate.
Trace simulate(const std::string& spec, Nanos spacing = 20 * kMs) {
  NetemModel model(parse_netem_spec(spec));
  Trace r;
  for (int i = 0; i < kPackets; ++i) {
    const Nanos now = i * spacing;
    const PacketFate f = model.next(now, 200);
    r.dropped.push_back(f.copies == 0);
    if (f.copies == 0) continue;
    r.delays_ms.push_back(static_cast<double>(f.due_ns - now) / 1e6);
    r.due.push_back(f.due_ns);
  }
  r.counts = model.counts();
  return r;
}

double mean(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size()); }

double stddev(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

double loss_fraction(const Trace& r) {
  return static_cast<double>(std::count(r.dropped.begin(), r.dropped.end(), true)) / kPackets;
}

TEST(NetemSpec, ParsesEveryKeywordInAnyOrder) {
  const NetemSpec s =
      parse_netem_spec("loss 1.5% 25%  delay 50ms 5ms 10% distribution normal duplicate 2% reorder 5% rate 10mbit seed 7");
  EXPECT_EQ(s.delay_ns, 50 * kMs);
  EXPECT_EQ(s.jitter_ns, 5 * kMs);
  EXPECT_DOUBLE_EQ(s.delay_correlation, 0.10);
  EXPECT_EQ(s.distribution, Distribution::kNormal);
  EXPECT_DOUBLE_EQ(s.loss, 0.015);
  EXPECT_DOUBLE_EQ(s.loss_correlation, 0.25);
  EXPECT_DOUBLE_EQ(s.duplicate, 0.02);
  EXPECT_DOUBLE_EQ(s.reorder, 0.05);
  EXPECT_DOUBLE_EQ(s.rate_bps, 10e6);
  EXPECT_EQ(s.seed, 7u);
  EXPECT_FALSE(s.in_order());
}

TEST(NetemSpec, UnitsAndDefaults) {
  EXPECT_EQ(parse_netem_spec("delay 1.5s").delay_ns, 1'500 * kMs);
  EXPECT_EQ(parse_netem_spec("delay 250us").delay_ns, 250'000);
  EXPECT_DOUBLE_EQ(parse_netem_spec("rate 1kbps").rate_bps, 8000.0);
  const NetemSpec s = parse_netem_spec("loss 10%");
  EXPECT_EQ(s.delay_ns, 0);
  EXPECT_EQ(s.distribution, Distribution::kUniform);
  EXPECT_TRUE(s.in_order());
  EXPECT_EQ(s.seed, 1u);
}

TEST(NetemSpec, DescribeRoundTrips) {
  const NetemSpec s = parse_netem_spec("delay 200ms 10ms distribution pareto loss 5% duplicate 1% seed 3");
  EXPECT_EQ(s.describe(), "delay 200ms 10ms distribution pareto loss 5% duplicate 1% seed 3");
  const NetemSpec again = parse_netem_spec(s.describe());
  EXPECT_EQ(again.jitter_ns, s.jitter_ns);
  EXPECT_EQ(again.distribution, s.distribution);
  EXPECT_DOUBLE_EQ(again.loss, s.loss);
}

// Each bad spec must fail with a message that names the offending token.
TEST(NetemSpec, BadTokenIsNamedInTheError) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"delay 50", "'50'"},                      // no unit
      {"delay 50ms jitter", "'jitter'"},         // unknown keyword
      {"loss 150%", "'150%'"},                   // above 100 %
      {"loss five%", "'five%'"},
      {"delay 50ms 5ms distribution weibull", "'weibull'"},
      {"rate 10furlongs", "'10furlongs'"},
      {"delay 10ms delay 20ms", "'delay'"},      // twice
      {"delay -5ms", "'-5ms'"},
      {"seed x", "'x'"},
      {"outage 8s", "'8s' needs a duration"},   // the duration is missing
      {"outage 8 2s", "'8'"},                   // no unit
      {"outage 8s 0s", "'outage'"},             // an outage of no length
  };
  for (const auto& [spec, token] : cases) {
    try {
      parse_netem_spec(spec);
      ADD_FAILURE() << "accepted: " << spec;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(token), std::string::npos) << spec << " -> " << e.what();
    }
  }
  EXPECT_THROW(parse_netem_spec(""), ConfigError);
  EXPECT_THROW(parse_netem_spec("loss"), ConfigError);
  EXPECT_THROW(parse_netem_spec("reorder 5%"), ConfigError);  // nothing to overtake without a delay
}

// Issue 6 fidelity: mean delay within ±0.5 ms of D and jitter σ within ±20 % of the distribution's, over 10⁴
// packets, for uniform (σ = J/√3) and normal (σ = J) jitter.
TEST(NetemModel, DelayAndJitterMatchTheSpec) {
  for (const Nanos d : {0, 20, 50, 100}) {
    for (const char* dist : {"", " distribution normal"}) {
      const std::string spec = "delay " + std::to_string(d) + "ms 5ms" + dist;
      const Trace r = simulate(spec);
      const double sigma = std::string(dist).empty() ? 5.0 / std::sqrt(3.0) : 5.0;
      if (d == 0) {  // delays are clamped at 0, so only the far side of the jitter is seen
        EXPECT_GE(*std::min_element(r.delays_ms.begin(), r.delays_ms.end()), 0.0) << spec;
        continue;
      }
      EXPECT_NEAR(mean(r.delays_ms), static_cast<double>(d), 0.5) << spec;
      EXPECT_NEAR(stddev(r.delays_ms), sigma, 0.2 * sigma) << spec;
    }
  }
}

TEST(NetemModel, DelayWithoutJitterIsExact) {
  const Trace r = simulate("delay 100ms");
  for (double ms : r.delays_ms) ASSERT_DOUBLE_EQ(ms, 100.0);
}

// Pareto jitter: the mean stays at D, the tail is on the late side only.
TEST(NetemModel, ParetoJitterHasALongLateTail) {
  const Trace r = simulate("delay 50ms 5ms distribution pareto");
  EXPECT_NEAR(mean(r.delays_ms), 50.0, 0.5);
  const auto [lo, hi] = std::minmax_element(r.delays_ms.begin(), r.delays_ms.end());
  EXPECT_GT(*lo, 50.0 - 5.0 * 0.6);  // the standardised Pareto(3) is bounded below by −1/√3
  EXPECT_GT(*hi, 50.0 + 4 * 5.0);
}

// Issue 6 fidelity: loss within ±0.5 percentage points over 10⁴ packets, with and without correlation.
TEST(NetemModel, LossRateMatchesTheSpec) {
  for (const double p : {1.0, 5.0, 10.0}) {
    for (const char* corr : {"", " 25%"}) {
      const std::string spec = "loss " + std::to_string(p) + "%" + corr;
      const Trace r = simulate(spec);
      EXPECT_NEAR(loss_fraction(r) * 100.0, p, 0.5) << spec;
      EXPECT_EQ(r.counts.dropped, static_cast<std::uint64_t>(std::count(r.dropped.begin(), r.dropped.end(), true)));
    }
  }
}

// Correlated loss comes in bursts: P(lost | previous lost) ≈ ρ + (1 − ρ)·p, well above p.
TEST(NetemModel, CorrelatedLossComesInBursts) {
  const Trace r = simulate("loss 5% 50%");
  int after_loss = 0, lost_after_loss = 0;
  for (std::size_t i = 1; i < r.dropped.size(); ++i) {
    if (!r.dropped[i - 1]) continue;
    ++after_loss;
    lost_after_loss += r.dropped[i] ? 1 : 0;
  }
  EXPECT_NEAR(static_cast<double>(lost_after_loss) / after_loss, 0.5 + 0.5 * 0.05, 0.08);
}

// Issue 6: identical seeds give identical drops and due times; another seed gives other drops.
TEST(NetemModel, SameSeedSameFate) {
  const Trace a = simulate("delay 50ms 5ms loss 5% duplicate 1% seed 42");
  const Trace b = simulate("delay 50ms 5ms loss 5% duplicate 1% seed 42");
  const Trace c = simulate("delay 50ms 5ms loss 5% duplicate 1% seed 43");
  EXPECT_EQ(a.dropped, b.dropped);
  EXPECT_EQ(a.due, b.due);
  EXPECT_NE(a.dropped, c.dropped);
}

// An outage drops everything that arrives in [start + AT, start + AT + DURATION) on the emulator's clock, and
// the link is as before after it (delay kept, nothing else dropped); it round-trips through describe().
TEST(NetemModel, AnOutageDropsEverythingInItsWindowOnly) {
  const NetemSpec spec = parse_netem_spec("delay 40ms outage 8s 2s");
  EXPECT_EQ(spec.outage_at_ns, 8'000'000'000);
  EXPECT_EQ(spec.outage_ns, 2'000'000'000);
  EXPECT_EQ(parse_netem_spec(spec.describe()).outage_ns, spec.outage_ns) << spec.describe();
  constexpr Nanos kStart = 5'000'000'000;  // the emulator's creation, on the caller's clock
  NetemModel m(spec, kStart);
  int dropped_inside = 0, dropped_outside = 0, inside = 0;
  for (Nanos t = 0; t < 12'000'000'000; t += 10 * kMs) {
    const PacketFate f = m.next(kStart + t, 100);
    const bool in_window = t >= 8'000'000'000 && t < 10'000'000'000;
    inside += in_window;
    if (f.copies == 0) (in_window ? dropped_inside : dropped_outside)++;
    EXPECT_EQ(f.outage, in_window) << t;
    if (f.copies > 0) EXPECT_EQ(f.due_ns, kStart + t + 40 * kMs) << t;
  }
  EXPECT_EQ(inside, 200);
  EXPECT_EQ(dropped_inside, inside);
  EXPECT_EQ(dropped_outside, 0);
  EXPECT_EQ(m.counts().outage_dropped, 200u);
}

// Packet N's fate depends on the seed and N only: arrival times change due times, never which packets drop.
TEST(NetemModel, DropsDoNotDependOnTiming) {
  const Trace slow = simulate("delay 50ms 5ms loss 5%", 20 * kMs);
  const Trace fast = simulate("delay 50ms 5ms loss 5%", kMs / 10);
  EXPECT_EQ(slow.dropped, fast.dropped);
}

// Dense traffic under jitter: without reorder the due times never go backwards (a best-effort reader would
// drop every overtaken sample); with reorder some packets do overtake.
TEST(NetemModel, InOrderUnlessReorderIsAsked) {
  const Trace fifo = simulate("delay 50ms 10ms", kMs);
  EXPECT_TRUE(std::is_sorted(fifo.due.begin(), fifo.due.end()));
  const Trace reorder = simulate("delay 50ms 10ms reorder 10%", kMs);
  EXPECT_FALSE(std::is_sorted(reorder.due.begin(), reorder.due.end()));
  EXPECT_NEAR(static_cast<double>(reorder.counts.reordered) / kPackets, 0.10, 0.01);
}

TEST(NetemModel, DuplicatesAtTheRequestedRate) {
  const Trace r = simulate("duplicate 5%");
  EXPECT_NEAR(static_cast<double>(r.counts.duplicated) / kPackets, 0.05, 0.005);
}

// 200 B at 160 kbit/s takes 10 ms on the wire: packets every 5 ms queue up behind each other.
TEST(NetemModel, RateSerialisesPackets) {
  NetemModel model(parse_netem_spec("rate 160kbit"));
  EXPECT_EQ(model.next(0, 200).due_ns, 10 * kMs);
  EXPECT_EQ(model.next(5 * kMs, 200).due_ns, 20 * kMs);
  EXPECT_EQ(model.next(100 * kMs, 200).due_ns, 110 * kMs);  // the link was idle again
}

}  // namespace
}  // namespace mmt::netem
