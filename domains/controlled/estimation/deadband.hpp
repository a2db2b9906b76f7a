#pragma once
// PerceptualDeadband (Hinterseer et al. 2008): a parameter update is worth the network and the operator's
// attention only when it would be felt. An estimate goes out when it is confident enough and a parameter moved by
// more than `fraction` of the value last sent (the library's at first); otherwise it is suppressed and counted.
// Confident enough: both μ and m at least min_confidence; or, while their split is not yet known, the friction
// force μ·m alone — then μ = μ·m / (the mass last sent) goes out with that mass unchanged, so the model renders
// the right friction force at once and its inertia waits for the split. Pure computation.
#include <cstdint>

#include "domains/controlled/estimation/friction_mass.hpp"

namespace mmt::controlled {

struct DeadbandConfig {
  double fraction = 0.10;        //!< --estimation-deadband: relative change that is felt, (0, 1]
  //! Both parameters at least this confident, [0, 1]: 0.3 is a standard deviation of 7 %, under the deadband,
  //! so what is sent is a change the operator would feel, not noise.
  double min_confidence = 0.3;
};

class PerceptualDeadband {
 public:
  //! Throws ConfigError on an invalid config; `friction`, `mass_kg` are what the master models now.
  PerceptualDeadband(const DeadbandConfig& config, double friction, double mass_kg);
  //! Whether `e` should be sent (then it becomes the value last sent). Unconfident estimates are neither sent nor
  //! counted as suppressed: they are not yet estimates.
  bool offer(const ParameterEstimate& e);
  double sent_friction() const { return friction_; }
  double sent_mass_kg() const { return mass_kg_; }
  std::uint64_t sent() const { return sent_; }
  std::uint64_t suppressed() const { return suppressed_; }
  //! The latest update sent carried the split (both μ and m confident), not only the friction force.
  bool sent_split() const { return sent_split_; }

 private:
  DeadbandConfig config_;
  double friction_, mass_kg_;
  std::uint64_t sent_ = 0, suppressed_ = 0;
  bool sent_split_ = false;
};

}  // namespace mmt::controlled
