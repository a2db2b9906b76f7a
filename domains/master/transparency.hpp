#pragma once
// Transparency of model-mediated teleoperation, measured live (as the MMT papers report it): the force the
// operator felt with command k against the contact force the slave met while executing command k. Pairing by the
// command's seq makes the figure independent of the delay: neither side's time stamps are compared. Only pairs
// where either side is in contact count (free motion is 0 N against 0 N). Telemetry thread only; no allocation.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>

#include "common/csv_log.hpp"
#include "common/histogram.hpp"
#include "domains/master/network_input.hpp"

namespace mmt::master {

class TransparencyMeter {
 public:
  //! With a directory, every pair also goes to DIR/transparency.csv (--log).
  explicit TransparencyMeter(const std::string& log_dir = "");
  //! Command `seq` went out; the operator felt `felt_force_n` with it (contact_id -1 when not in contact).
  void sent(std::uint64_t seq, const Eigen::Vector3d& felt_force_n, int contact_id);
  //! A slave state: pairs it with its command when that command is still remembered.
  void received(const SlaveSample& s);

  std::uint64_t pairs() const { return pairs_; }
  double rms_n() const;
  //! {force_error_n {rms, p99, max, count}, pairs, unmatched, felt_force_mean_n, slave_force_mean_n}
  nlohmann::json summary() const;

 private:
  static constexpr std::size_t kRemembered = 4096;  // 16 s of commands at 250 Hz: far beyond any round trip
  struct Sent {
    std::uint64_t seq = 0;
    std::array<double, 3> force{};
    std::int32_t contact = -1;
  };
  std::array<Sent, kRemembered> sent_{};
  Histogram error_un_;  // |felt − slave| per pair, µN
  double sum_sq_ = 0.0, felt_sum_ = 0.0, slave_sum_ = 0.0;
  std::uint64_t pairs_ = 0, unmatched_ = 0;
  CsvLog log_;
};

}  // namespace mmt::master
