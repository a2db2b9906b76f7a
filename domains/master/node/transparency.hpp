#pragma once
// Transparency of model-mediated teleoperation, measured live (as the MMT papers report it): the force the
// operator felt with command k against the contact force the slave met while executing command k. Pairing by the
// command's seq makes the figure independent of the delay: neither side's time stamps are compared. Only pairs
// where either side is in contact count (free motion is 0 N against 0 N), split by phase so the remaining error is
// attributable: onset (one side touches, the other not yet), steady (both touch), release (one side let go).
// Telemetry thread only; no allocation.
// PushMeter cuts the run into pushes (the operator touching an object, gaps under kGapS merged) and says per
// push how far the local model moved the object and how far the real one went (the truth, --evaluate), and the
// force error of the commands sent during it — the figures of the estimation experiment (README).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>

#include "common/csv_log.hpp"
#include "common/histogram.hpp"
#include "domains/master/model/model_mailbox.hpp"
#include "domains/master/node/network_input.hpp"
#include "domains/master/node/truth_board.hpp"

namespace mmt::master {

class TransparencyMeter {
 public:
  //! With a directory, every pair also goes to DIR/transparency.csv (--log).
  explicit TransparencyMeter(const std::string& log_dir = "");
  //! Command `seq` went out; the operator felt `felt_force_n` with it (contact_id -1 when not in contact).
  //! `push` is the push in progress (PushMeter), or -1.
  void sent(std::uint64_t seq, const Eigen::Vector3d& felt_force_n, int contact_id, int push = -1);
  //! A slave state: pairs it with its command when that command is still remembered.
  void received(const SlaveSample& s);

  std::uint64_t pairs() const { return pairs_; }
  double rms_n() const;
  //! The force just-noticeable difference as a fraction of the force held.
  static constexpr double kJndFraction = 0.10;
  //! {force_error_n {rms, p99, max, count}, force_error_jnd (rms over kJndFraction of the mean felt force in
  //! contact; 0 without pairs), force_error_phases {onset, steady, release: {rms_n, pairs,
  //! share (of the squared error)}}, pairs, unmatched, felt_force_mean_n, slave_force_mean_n}
  nlohmann::json summary() const;
  static constexpr int kMaxPushes = 256;
  //! Force error RMS of the pairs whose command went out during push `push` (0 without pairs), and their count.
  double push_rms_n(int push) const;
  std::uint64_t push_pairs(int push) const;
  //! Force error RMS of the pairs that touched object `object_id` (the felt contact's object, else the slave's),
  //! 0 without pairs, and their count; ids above kMaxObjectId are not counted per object.
  static constexpr std::uint32_t kMaxObjectId = ModelMailbox::kMaxObjects;
  double object_rms_n(std::uint32_t object_id) const;
  std::uint64_t object_pairs(std::uint32_t object_id) const;

 private:
  static constexpr std::size_t kRemembered = 4096;  // 16 s of commands at 250 Hz: far beyond any round trip
  struct Sent {
    std::uint64_t seq = 0;
    std::array<double, 3> force{};
    std::int32_t contact = -1;
    std::int32_t push = -1;
  };
  std::array<double, kMaxPushes> push_sum_sq_{};
  std::array<std::uint64_t, kMaxPushes> push_pairs_{};
  std::array<Sent, kRemembered> sent_{};
  std::array<double, kMaxObjectId + 1> object_sum_sq_{};  // by object id
  std::array<std::uint64_t, kMaxObjectId + 1> object_pairs_{};
  enum Phase { kOnset, kSteady, kRelease, kPhases };
  Phase phase_ = kOnset;  // of the current contact episode
  std::array<double, kPhases> phase_sum_sq_{};
  std::array<std::uint64_t, kPhases> phase_pairs_{};
  Histogram error_un_;  // |felt − slave| per pair, µN
  double sum_sq_ = 0.0, felt_sum_ = 0.0, slave_sum_ = 0.0;
  std::uint64_t pairs_ = 0, unmatched_ = 0;
  CsvLog log_;
};

class PushMeter {
 public:
  static constexpr double kGapS = 0.3;  //!< contact gaps shorter than this belong to one push
  //! At the end, a push still touched this long after the latest truth's capture went on after the remote side
  //! stopped: its remote distance is known only up to the last truth seen during it, and it is compared with the
  //! model's distance up to the same moment (`observed_s` says how much of the push that covers); a push that saw
  //! no truth at all has no remote_push_mm and no mismatch_mm.
  static constexpr double kTruthGoneS = 0.5;
  //! One operator sample (telemetry thread): the felt contact now; the model and (when given) the truth are read
  //! for the touched object. Returns the push in progress (its index), or -1.
  int on_sample(Nanos now_ns, int contact_id, ModelMailbox& mailbox, const TruthBoard* truth);
  //! At the end of the run: closes the last push (its real distance is measured against the truth now).
  void finish(const TruthBoard* truth);
  //! [{object_id, start_s, duration_s, local_push_mm, remote_push_mm (with truth), mismatch_mm,
  //!   force_error_rms_n, pairs, model_revision (0: the library's parameters; >= 1: a learned update had
  //!   arrived by the push's end), cut_by_end (touched within kGapS of the run's end, or the
  //!   remote side stopped during it: its figures cover only part of a push and are not to be judged as a whole
  //!   one's), observed_s (only for a push that outlived the remote side)}], times from the first push.
  nlohmann::json summary(const TransparencyMeter& transparency) const;

 private:
  struct Push {
    std::uint32_t object_id = 0;
    int slot = -1;
    Nanos start_ns = 0, last_contact_ns = 0;
    std::array<double, 2> model_start{}, model_end{}, truth_start{};
    bool has_truth = false;
    // The latest truth seen while touching, and the model then: what a push that outlived the truth is judged by.
    std::array<double, 2> truth_last{}, model_at_truth_last{};
    Nanos truth_last_ns = 0, seen_last_ns = 0;
    bool truncated = false;  // the remote side stopped during it
    bool cut = false;        // still touched when the run ended (or truncated)
    double remote_m = -1.0;  // set when the next push starts (the object rests between pushes)
    std::uint32_t revision = 0;  // the learned model revision the object had (received) while touched, latest
  };
  static void note_truth(Push& p, Nanos now_ns, const SeqLock<PoseSample>& slot);
  std::array<Push, TransparencyMeter::kMaxPushes> pushes_{};
  int count_ = 0;
  bool active_ = false;
};

}  // namespace mmt::master
