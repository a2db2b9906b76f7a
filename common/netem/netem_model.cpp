#include "common/netem/netem_model.hpp"

#include <algorithm>
#include <cmath>

namespace mmt::netem {
namespace {
// Pareto with shape 3 (finite variance, heavy right tail), standardised: mean 1.5, σ = √3/2 for x_m = 1.
constexpr double kParetoShape = 3.0;
const double kParetoMean = kParetoShape / (kParetoShape - 1.0);
const double kParetoSigma = std::sqrt(kParetoShape / ((kParetoShape - 1.0) * (kParetoShape - 1.0) * (kParetoShape - 2.0)));
}  // namespace

NetemModel::NetemModel(const NetemSpec& spec, Nanos start_ns)
    : spec_(spec),
      start_ns_(start_ns),
      sigma_ns_(spec.distribution == Distribution::kUniform ? static_cast<double>(spec.jitter_ns) / std::sqrt(3.0)
                                                            : static_cast<double>(spec.jitter_ns)),
      rng_(static_cast<std::mt19937::result_type>(spec.seed)) {}

double NetemModel::uniform() { return (static_cast<double>(rng_()) + 0.5) / 4294967296.0; }

double NetemModel::jitter_draw(double u1, double u2) const {
  switch (spec_.distribution) {
    case Distribution::kUniform: return std::sqrt(3.0) * (2.0 * u1 - 1.0);
    case Distribution::kNormal: return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
    case Distribution::kPareto: return (std::pow(u1, -1.0 / kParetoShape) - kParetoMean) / kParetoSigma;
  }
  return 0.0;
}

PacketFate NetemModel::next(Nanos now_ns, std::size_t bytes) {
  const double u_loss = uniform(), u_dup = uniform(), u_reorder = uniform(), u1 = uniform(), u2 = uniform();
  ++counts_.packets;
  PacketFate f;
  const Nanos since_start = now_ns - start_ns_;
  if (spec_.outage_ns > 0 && since_start >= spec_.outage_at_ns && since_start < spec_.outage_at_ns + spec_.outage_ns) {
    ++counts_.dropped;
    ++counts_.outage_dropped;
    f.copies = 0;
    f.due_ns = now_ns;
    f.outage = true;
    return f;
  }

  const double rho = spec_.loss_correlation;
  const double p_loss = last_lost_ ? spec_.loss + rho * (1.0 - spec_.loss) : spec_.loss * (1.0 - rho);
  last_lost_ = u_loss < p_loss;
  if (last_lost_) {
    ++counts_.dropped;
    f.copies = 0;
    f.due_ns = now_ns;
    return f;
  }
  if (u_dup < spec_.duplicate) {
    ++counts_.duplicated;
    f.copies = 2;
  }

  Nanos t_tx = now_ns;
  if (spec_.rate_bps > 0.0) {
    t_tx = std::max(now_ns, link_free_) +
           static_cast<Nanos>(std::llround(8.0 * static_cast<double>(bytes) / spec_.rate_bps * 1e9));
    link_free_ = t_tx;
  }
  if (u_reorder < spec_.reorder) {
    ++counts_.reordered;
    f.reordered = true;
    f.due_ns = t_tx;
    return f;
  }
  const double r = spec_.delay_correlation;
  last_z_ = r * last_z_ + std::sqrt(1.0 - r * r) * jitter_draw(u1, u2);
  const double delay = std::max(0.0, static_cast<double>(spec_.delay_ns) + sigma_ns_ * last_z_);
  f.due_ns = t_tx + static_cast<Nanos>(std::llround(delay));
  if (spec_.in_order()) f.due_ns = std::max(f.due_ns, last_due_);
  last_due_ = f.due_ns;
  return f;
}

}  // namespace mmt::netem
