#include "domains/master/transparency.hpp"

#include <cmath>

#include "common/summary.hpp"

namespace mmt::master {

TransparencyMeter::TransparencyMeter(const std::string& log_dir)
    : log_(log_dir, "transparency",
           "command_seq,felt_x,felt_y,felt_z,felt_contact,slave_x,slave_y,slave_z,slave_contact,error_n") {}

void TransparencyMeter::sent(std::uint64_t seq, const Eigen::Vector3d& f, int contact_id) {
  sent_[seq % kRemembered] = Sent{seq, {f.x(), f.y(), f.z()}, contact_id};
}

void TransparencyMeter::received(const SlaveSample& s) {
  if (s.holding || s.command_seq == 0) return;
  const Sent& k = sent_[s.command_seq % kRemembered];
  if (k.seq != s.command_seq) {
    ++unmatched_;
    return;
  }
  if (k.contact < 0 && s.contact_id < 0) return;
  const Eigen::Vector3d felt(k.force[0], k.force[1], k.force[2]);
  const Eigen::Vector3d met(s.contact_force[0], s.contact_force[1], s.contact_force[2]);
  const double e = (felt - met).norm();
  error_un_.record(static_cast<std::int64_t>(e * 1e6));
  sum_sq_ += e * e;
  felt_sum_ += felt.norm();
  slave_sum_ += met.norm();
  ++pairs_;
  if (log_.enabled())
    log_.row("%llu,%.4f,%.4f,%.4f,%d,%.4f,%.4f,%.4f,%d,%.4f", static_cast<unsigned long long>(s.command_seq),
             felt.x(), felt.y(), felt.z(), k.contact, met.x(), met.y(), met.z(), s.contact_id, e);
}

double TransparencyMeter::rms_n() const { return pairs_ > 0 ? std::sqrt(sum_sq_ / static_cast<double>(pairs_)) : 0.0; }

nlohmann::json TransparencyMeter::summary() const {
  nlohmann::json e = stats_json(error_un_, 1e-6);
  e["rms"] = rms_n();
  const double n = static_cast<double>(std::max<std::uint64_t>(pairs_, 1));
  return {{"force_error_n", e},
          {"pairs", pairs_},
          {"unmatched", unmatched_},
          {"felt_force_mean_n", felt_sum_ / n},
          {"slave_force_mean_n", slave_sum_ / n}};
}

}  // namespace mmt::master
