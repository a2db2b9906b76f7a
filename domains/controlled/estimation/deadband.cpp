#include "domains/controlled/estimation/deadband.hpp"

#include <algorithm>
#include <cmath>

#include "common/error.hpp"

namespace mmt::controlled {
namespace {
// A friction near zero would make any change "large": relative to at least 0.05.
double relative_change(double now, double before, double floor) {
  return std::abs(now - before) / std::max(std::abs(before), floor);
}
}  // namespace

PerceptualDeadband::PerceptualDeadband(const DeadbandConfig& c, double friction, double mass_kg)
    : config_(c), friction_(friction), mass_kg_(mass_kg) {
  MMT_THROW_UNLESS(c.fraction > 0.0 && c.fraction <= 1.0, "--estimation-deadband must be in (0, 1]");
  MMT_THROW_UNLESS(c.min_confidence >= 0.0 && c.min_confidence <= 1.0, "deadband confidence must be in [0, 1]");
}

bool PerceptualDeadband::offer(const ParameterEstimate& e) {
  const bool split = e.friction_confidence >= config_.min_confidence && e.mass_confidence >= config_.min_confidence;
  if (!split && e.friction_force_confidence < config_.min_confidence) return false;
  const double friction = split ? e.friction : e.friction_force_kg / mass_kg_;
  const double mass = split ? e.mass_kg : mass_kg_;
  const bool felt = relative_change(friction, friction_, 0.05) > config_.fraction ||
                    relative_change(mass, mass_kg_, 1e-3) > config_.fraction;
  if (!felt) {
    ++suppressed_;
    return false;
  }
  friction_ = friction;
  mass_kg_ = mass;
  sent_split_ = split;
  ++sent_;
  return true;
}

}  // namespace mmt::controlled
