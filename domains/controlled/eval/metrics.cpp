#include "domains/controlled/eval/metrics.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <pcl/kdtree/kdtree_flann.h>

#include "common/error.hpp"
#include "domains/controlled/tracking/tracker.hpp"

namespace mmt::controlled {
namespace {
constexpr double kRadToDeg = 180.0 / M_PI;

// Per-frame accuracy: RMS and mean errors (over the box's symmetries), success rate, ADD-S AUC.
void accuracy(const std::vector<Pose>& est, const std::vector<Pose>& truth, const Eigen::Vector3d& box_size,
              const Eigen::Vector3d& box_centre, Symmetry symmetry, const Pose& frame, TrackingMetrics& m) {
  // Model points for ADD-S: the box surface at ~1 cm; the closest true model point of each estimated one is found
  // in the model's own frame by a k-d tree (all pairs cost 10 s over a thousand frames: a stopped run waited).
  const auto model_cloud = sample_box_surface(box_size, 0.01);
  std::vector<Eigen::Vector3d> model;
  for (auto& p : model_cloud->points) {
    p.x += static_cast<float>(box_centre.x()), p.y += static_cast<float>(box_centre.y());
    p.z += static_cast<float>(box_centre.z());
    model.emplace_back(p.x, p.y, p.z);
  }
  pcl::KdTreeFLANN<pcl::PointXYZ> nearest;
  nearest.setInputCloud(model_cloud);
  std::vector<int> index(1);
  std::vector<float> sq_distance(1);

  Eigen::Vector3d t2 = Eigen::Vector3d::Zero(), r2 = Eigen::Vector3d::Zero();
  double t_sum = 0, r_sum = 0;
  int success = 0;
  std::vector<double> adds(est.size());
  for (std::size_t i = 0; i < est.size(); ++i) {
    const Pose e = closest_symmetric(est[i], truth[i], symmetry, frame);
    const Eigen::Vector3d dt = e.position - truth[i].position;
    t2 += dt.cwiseAbs2();
    const Eigen::Matrix3d re = truth[i].orientation.toRotationMatrix().transpose() * e.orientation.toRotationMatrix();
    // ZYX (yaw-pitch-roll) angles of the error rotation.
    const double roll = std::atan2(re(2, 1), re(2, 2));
    const double pitch = std::asin(std::clamp(-re(2, 0), -1.0, 1.0));
    const double yaw = std::atan2(re(1, 0), re(0, 0));
    r2 += Eigen::Vector3d(roll, pitch, yaw).cwiseAbs2();
    const double terr = dt.norm(), rerr = rotation_angle(e, truth[i]);
    t_sum += terr;
    r_sum += rerr;
    success += terr < 0.05 && rerr * kRadToDeg < 5.0;
    // ADD-S: mean distance from each estimated model point to the closest true model point.
    double s = 0;
    const Pose to_truth_frame = truth[i].inverse();
    for (const auto& x : model) {
      const Eigen::Vector3f q = (to_truth_frame * (est[i] * x)).cast<float>();
      nearest.nearestKSearch(pcl::PointXYZ(q.x(), q.y(), q.z()), 1, index, sq_distance);
      s += std::sqrt(static_cast<double>(sq_distance[0]));
    }
    adds[i] = s / static_cast<double>(model.size());
  }
  const double n = static_cast<double>(est.size());
  m.trans_rms_mm = (t2 / n).cwiseSqrt() * 1e3;
  m.rot_rms_deg = (r2 / n).cwiseSqrt() * kRadToDeg;
  m.trans_mean_mm = t_sum / n * 1e3;
  m.rot_mean_deg = r_sum / n * kRadToDeg;
  m.success_rate = success / n;
  // AUC of the ADD-S accuracy curve over thresholds 0..10 cm (1 mm steps), normalised to [0, 1].
  double auc = 0;
  for (int k = 1; k <= 100; ++k) {
    const double thr = k * 0.001;
    auc += static_cast<double>(std::count_if(adds.begin(), adds.end(), [&](double a) { return a < thr; })) / n;
  }
  m.adds_auc = auc / 100.0;

}

// Static jitter over consecutive frames whose truth did not move; returns the frames where it moved.
// The rotation between two poses of an object with `symmetry`, its unobservable part left out.
double symmetric_angle(const Pose& a, const Pose& b, Symmetry symmetry, const Pose& frame) {
  return rotation_angle(closest_symmetric(a, b, symmetry, frame), b);
}

std::vector<std::size_t> static_jitter(const std::vector<Pose>& est, const std::vector<Pose>& truth,
                                       Symmetry symmetry, const Pose& frame, TrackingMetrics& m) {
  // Static jitter: consecutive frames whose truth did not move.
  double jt = 0, jr = 0;
  std::vector<std::size_t> moving;
  for (std::size_t i = 1; i < est.size(); ++i) {
    const bool still = translation_distance(truth[i], truth[i - 1]) < 1e-7 && rotation_angle(truth[i], truth[i - 1]) < 1e-7;
    if (still) {
      jt += symmetric_translation_distance(est[i], est[i - 1], symmetry, frame);
      jr += symmetric_angle(est[i], est[i - 1], symmetry, frame);
      ++m.static_pairs;
    } else {
      moving.push_back(i);
    }
  }
  if (m.static_pairs > 0) {
    m.static_jitter_mm = jt / m.static_pairs * 1e3;
    m.static_jitter_deg = jr / m.static_pairs * kRadToDeg;
  }
  m.moving_frames = static_cast<int>(moving.size());
  return moving;

}

// Filtering delay: the lag L (0..10 frames, refined by a parabola) minimising the estimate's distance to the
// truth L frames earlier, over moving frames; the pose distance combines position and rotation (1° ~ 1 mm).
void filter_delay(const std::vector<Pose>& est, const std::vector<Pose>& truth,
                  const std::vector<std::size_t>& moving, Symmetry symmetry, const Pose& frame, TrackingMetrics& m) {
  if (moving.size() >= 10) {
    std::array<double, 11> cost{};
    for (int lag = 0; lag <= 10; ++lag) {
      double c = 0;
      int used = 0;
      for (const auto i : moving) {
        if (i < static_cast<std::size_t>(lag)) continue;
        const Pose& tl = truth[i - static_cast<std::size_t>(lag)];
        const double dp = symmetric_translation_distance(est[i], tl, symmetry, frame) * 1e3;
        const double dr = symmetric_angle(est[i], tl, symmetry, frame) * kRadToDeg;
        c += dp * dp + dr * dr;
        ++used;
      }
      cost[static_cast<std::size_t>(lag)] = used > 0 ? c / used : 1e300;
    }
    const auto best = static_cast<int>(std::min_element(cost.begin(), cost.end()) - cost.begin());
    double delay = best;
    if (best > 0 && best < 10) {
      const double a = cost[static_cast<std::size_t>(best - 1)], b = cost[static_cast<std::size_t>(best)],
                   c = cost[static_cast<std::size_t>(best + 1)];
      const double den = a - 2 * b + c;
      if (den > 1e-12) delay += 0.5 * (a - c) / den;
    }
    m.filter_delay_frames = delay;
  }
}

}  // namespace

TrackingMetrics compute_metrics(const std::vector<Pose>& est, const std::vector<Pose>& truth,
                                const Eigen::Vector3d& box_size, Symmetry symmetry, const Pose& frame,
                                const Eigen::Vector3d& box_centre) {
  MMT_THROW_UNLESS(est.size() == truth.size(), "metrics: one estimate per truth");
  TrackingMetrics m;
  m.frames = static_cast<int>(est.size());
  if (est.empty()) return m;
  accuracy(est, truth, box_size, box_centre, symmetry, frame, m);
  filter_delay(est, truth, static_jitter(est, truth, symmetry, frame, m), symmetry, frame, m);
  return m;
}

nlohmann::json TrackingMetrics::to_json() const {
  return {{"trans_rms_mm", {trans_rms_mm.x(), trans_rms_mm.y(), trans_rms_mm.z()}},
          {"rot_rms_deg", {rot_rms_deg.x(), rot_rms_deg.y(), rot_rms_deg.z()}},
          {"trans_mean_mm", trans_mean_mm},
          {"rot_mean_deg", rot_mean_deg},
          {"adds_auc", adds_auc},
          {"success_rate", success_rate},
          {"static_jitter_mm", static_jitter_mm},
          {"static_jitter_deg", static_jitter_deg},
          {"filter_delay_frames", filter_delay_frames},
          {"frames", frames},
          {"static_pairs", static_pairs},
          {"moving_frames", moving_frames}};
}

std::vector<std::pair<double, double>> magnitude_spectrum(const std::vector<double>& x, double rate_hz) {
  std::vector<std::pair<double, double>> out;
  const std::size_t n = x.size();
  if (n < 2) return out;
  double mean = 0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(n);
  for (std::size_t k = 0; k <= n / 2; ++k) {
    double re = 0, im = 0;
    for (std::size_t t = 0; t < n; ++t) {
      const double a = -2.0 * M_PI * static_cast<double>(k * t) / static_cast<double>(n);
      re += (x[t] - mean) * std::cos(a);
      im += (x[t] - mean) * std::sin(a);
    }
    out.emplace_back(static_cast<double>(k) * rate_hz / static_cast<double>(n),
                     2.0 * std::sqrt(re * re + im * im) / static_cast<double>(n));
  }
  return out;
}

}  // namespace mmt::controlled
