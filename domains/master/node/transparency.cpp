#include "domains/master/node/transparency.hpp"

#include <cmath>
#include <optional>

#include "common/summary.hpp"

namespace mmt::master {

TransparencyMeter::TransparencyMeter(const std::string& log_dir)
    : log_(log_dir, "transparency",
           "command_seq,felt_x,felt_y,felt_z,felt_contact,slave_x,slave_y,slave_z,slave_contact,error_n") {}

void TransparencyMeter::sent(std::uint64_t seq, const Eigen::Vector3d& f, int contact_id, int push) {
  sent_[seq % kRemembered] = Sent{seq, {f.x(), f.y(), f.z()}, contact_id, push < kMaxPushes ? push : -1};
}

double TransparencyMeter::push_rms_n(int push) const {
  const auto i = static_cast<std::size_t>(push);
  return push_pairs_[i] > 0 ? std::sqrt(push_sum_sq_[i] / static_cast<double>(push_pairs_[i])) : 0.0;
}
std::uint64_t TransparencyMeter::push_pairs(int push) const { return push_pairs_[static_cast<std::size_t>(push)]; }

void TransparencyMeter::received(const SlaveSample& s) {
  if (s.holding || s.command_seq == 0) return;
  const Sent& k = sent_[s.command_seq % kRemembered];
  if (k.seq != s.command_seq) {
    ++unmatched_;
    return;
  }
  if (k.contact < 0 && s.contact_id < 0) {
    phase_ = kOnset;  // the next contact episode starts
    return;
  }
  const bool both = k.contact >= 0 && s.contact_id >= 0;
  phase_ = both ? kSteady : phase_ == kOnset ? kOnset : kRelease;
  const Eigen::Vector3d felt(k.force[0], k.force[1], k.force[2]);
  const Eigen::Vector3d met(s.contact_force[0], s.contact_force[1], s.contact_force[2]);
  const double e = (felt - met).norm();
  error_un_.record(static_cast<std::int64_t>(e * 1e6));
  sum_sq_ += e * e;
  felt_sum_ += felt.norm();
  slave_sum_ += met.norm();
  ++pairs_;
  phase_sum_sq_[phase_] += e * e;
  ++phase_pairs_[phase_];
  const int touched = k.contact >= 1 ? k.contact : s.contact_id;
  if (touched >= 1 && touched <= static_cast<int>(kMaxObjectId)) {
    object_sum_sq_[static_cast<std::size_t>(touched)] += e * e;
    ++object_pairs_[static_cast<std::size_t>(touched)];
  }
  if (k.push >= 0) {
    push_sum_sq_[static_cast<std::size_t>(k.push)] += e * e;
    ++push_pairs_[static_cast<std::size_t>(k.push)];
  }
  if (log_.enabled())
    log_.row("%llu,%.4f,%.4f,%.4f,%d,%.4f,%.4f,%.4f,%d,%.4f", static_cast<unsigned long long>(s.command_seq),
             felt.x(), felt.y(), felt.z(), k.contact, met.x(), met.y(), met.z(), s.contact_id, e);
}

double TransparencyMeter::object_rms_n(std::uint32_t id) const {
  if (id > kMaxObjectId || object_pairs_[id] == 0) return 0.0;
  return std::sqrt(object_sum_sq_[id] / static_cast<double>(object_pairs_[id]));
}

std::uint64_t TransparencyMeter::object_pairs(std::uint32_t id) const { return id > kMaxObjectId ? 0 : object_pairs_[id]; }

double TransparencyMeter::rms_n() const { return pairs_ > 0 ? std::sqrt(sum_sq_ / static_cast<double>(pairs_)) : 0.0; }

nlohmann::json TransparencyMeter::summary() const {
  nlohmann::json e = stats_json(error_un_, 1e-6);
  e["rms"] = rms_n();
  const double n = static_cast<double>(std::max<std::uint64_t>(pairs_, 1));
  nlohmann::json phases;
  const char* names[kPhases] = {"onset", "steady", "release"};
  for (int p = 0; p < kPhases; ++p) {
    const double count = static_cast<double>(phase_pairs_[p]);
    phases[names[p]] = {{"rms_n", count > 0 ? std::sqrt(phase_sum_sq_[p] / count) : 0.0},
                        {"pairs", phase_pairs_[p]},
                        {"share", sum_sq_ > 0.0 ? phase_sum_sq_[p] / sum_sq_ : 0.0}};
  }
  // In just-noticeable differences: a hand tells forces apart from ~10 % of the force it holds (Pang, Tan &
  // Durlach 1991; Allin, Matsuoka & Klatzky 2002), so 1 JND is the error the operator cannot feel.
  const double jnd_n = kJndFraction * felt_sum_ / n;
  return {{"force_error_n", e},
          {"force_error_jnd", pairs_ > 0 && jnd_n > 0.0 ? rms_n() / jnd_n : 0.0},
          {"force_error_phases", phases},
          {"pairs", pairs_},
          {"unmatched", unmatched_},
          {"felt_force_mean_n", felt_sum_ / n},
          {"slave_force_mean_n", slave_sum_ / n}};
}

namespace {
std::optional<std::array<double, 2>> xy(const SeqLock<PoseSample>& lock) {
  const std::optional<PoseSample> p = lock.load();
  if (!p) return std::nullopt;
  return std::array<double, 2>{p->position[0], p->position[1]};
}
double distance(const std::array<double, 2>& a, const std::array<double, 2>& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1]);
}
}  // namespace

int PushMeter::on_sample(Nanos now_ns, int contact_id, ModelMailbox& mailbox, const TruthBoard* truth) {
  if (active_) {
    Push& p = pushes_[static_cast<std::size_t>(count_ - 1)];
    if (contact_id == static_cast<int>(p.object_id)) {
      p.last_contact_ns = now_ns;
      if (const auto m = xy(mailbox.model(p.slot))) p.model_end = *m;
      if (truth) note_truth(p, now_ns, truth->slot(p.slot));
      if (const auto q = mailbox.parameters(p.slot).load()) p.revision = q->revision;
    } else if (to_seconds(now_ns - p.last_contact_ns) > kGapS) {
      active_ = false;
    }
    if (active_) return count_ - 1;
  }
  if (contact_id <= 0 || count_ >= static_cast<int>(pushes_.size())) return -1;
  int slot = -1;
  for (int s = 0; s < mailbox.object_count(); ++s)
    if (mailbox.object_id(s) == static_cast<std::uint32_t>(contact_id)) slot = s;
  const auto model = slot >= 0 ? xy(mailbox.model(slot)) : std::nullopt;
  if (!model) return -1;
  Push& p = pushes_[static_cast<std::size_t>(count_)];
  p = Push{};
  p.object_id = static_cast<std::uint32_t>(contact_id);
  p.slot = slot;
  p.start_ns = p.last_contact_ns = now_ns;
  p.model_start = p.model_end = *model;
  if (truth)
    if (const auto t = xy(truth->slot(slot))) {
      p.truth_start = *t;
      p.has_truth = true;
      note_truth(p, now_ns, truth->slot(slot));
    }
  // The object rested since its previous push: the truth now ends that push's real distance.
  for (int i = count_ - 1; i >= 0; --i) {
    Push& before = pushes_[static_cast<std::size_t>(i)];
    if (before.object_id != p.object_id) continue;
    if (before.has_truth && p.has_truth) before.remote_m = distance(before.truth_start, p.truth_start);
    break;
  }
  active_ = true;
  return count_++;
}

void PushMeter::finish(const TruthBoard* truth) {
  if (active_ && count_ > 0) pushes_[static_cast<std::size_t>(count_ - 1)].cut = true;
  active_ = false;
  if (!truth) return;
  for (int i = 0; i < count_; ++i) {
    Push& p = pushes_[static_cast<std::size_t>(i)];
    if (p.remote_m >= 0.0 || !p.has_truth) continue;
    const auto sample = truth->slot(p.slot).load();
    if (!sample) continue;
    if (sample->capture_ns >= p.last_contact_ns - from_seconds(kTruthGoneS)) {
      p.remote_m = distance(p.truth_start, {sample->position[0], sample->position[1]});
      continue;
    }
    // The remote side stopped (its truth with it) while the operator still pushed the model: both distances are
    // taken up to the last truth seen during the push.
    if (p.seen_last_ns <= p.start_ns) continue;
    p.truncated = p.cut = true;
    p.remote_m = distance(p.truth_start, p.truth_last);
  }
}

void PushMeter::note_truth(Push& p, Nanos now_ns, const SeqLock<PoseSample>& slot) {
  const std::optional<PoseSample> t = slot.load();
  if (!t || t->capture_ns == p.truth_last_ns) return;
  p.truth_last = {t->position[0], t->position[1]};
  p.truth_last_ns = t->capture_ns;
  p.seen_last_ns = now_ns;
  p.model_at_truth_last = p.model_end;
}

nlohmann::json PushMeter::summary(const TransparencyMeter& transparency) const {
  nlohmann::json list = nlohmann::json::array();
  const Nanos t0 = count_ > 0 ? pushes_[0].start_ns : 0;
  for (int i = 0; i < count_; ++i) {
    const Push& p = pushes_[static_cast<std::size_t>(i)];
    const double local_mm = distance(p.model_start, p.model_end) * 1e3;
    const double compared_mm = distance(p.model_start, p.truncated ? p.model_at_truth_last : p.model_end) * 1e3;
    nlohmann::json o = {{"object_id", p.object_id},
                        {"start_s", to_seconds(p.start_ns - t0)},
                        {"duration_s", to_seconds(p.last_contact_ns - p.start_ns)},
                        {"local_push_mm", local_mm},
                        {"force_error_rms_n", transparency.push_rms_n(i)},
                        {"pairs", transparency.push_pairs(i)},
                        {"model_revision", p.revision},
                        {"cut_by_end", p.cut}};
    if (p.remote_m >= 0.0) {
      o["remote_push_mm"] = p.remote_m * 1e3;
      o["mismatch_mm"] = std::abs(compared_mm - p.remote_m * 1e3);
      if (p.truncated) o["observed_s"] = to_seconds(p.seen_last_ns - p.start_ns);
    }
    list.push_back(o);
  }
  return list;
}

}  // namespace mmt::master
