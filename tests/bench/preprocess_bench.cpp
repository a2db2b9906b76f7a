// Preprocessing cost per stage (ROI crop, floor height cut, voxel grid) on synthetic Kinect v1 frames at 5, 10
// and 20 mm leaves, plus the one-off first-frame costs (floor RANSAC, initial-pose detection). Prints figures;
// never pass/fail. Usage: mmt-bench-preprocess [--frames N] (see --help).
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "common/cli.hpp"
#include "common/histogram.hpp"
#include "common/main_support.hpp"
#include "domains/controlled/sensing/detection.hpp"
#include "domains/controlled/sensing/preprocess.hpp"
#include "domains/controlled/sim/synthetic_scene.hpp"

namespace {

int run(int argc, char** argv) {
  using namespace mmt::controlled;
  using Clock = std::chrono::steady_clock;
  int frames = 100;
  mmt::CliParser cli("mmt-bench-preprocess",
                     "Preprocessing time per stage (ROI crop, floor cut, voxel grid) at 5, 10 and 20 mm leaves on "
                     "synthetic Kinect v1 frames, and the first frame's floor RANSAC and detection. Prints figures.");
  cli.option("frames", "N", &frames, "frames timed per leaf", 1, 1000000);
  if (!cli.parse(argc, argv)) {
    std::fputs(cli.help().c_str(), stdout);
    return 0;
  }
  SyntheticConfig sc;
  sc.scenario = Scenario::Translate;
  const SyntheticScene scene(sc);
  std::vector<Frame> clip;
  for (int i = 0; i < 30; ++i) clip.push_back(scene.render(static_cast<std::uint64_t>(i) * 5));
  const auto ms = [](Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); };

  std::printf("preprocessing, synthetic Kinect v1 640x480 translate scene, %d frames per leaf, ms per frame\n", frames);
  std::printf("%-8s %-5s %10s %10s %10s %10s %10s %8s\n", "leaf", "roi", "roi mean", "floor mean", "voxel mean",
              "total mean", "total p99", "points");
  for (double leaf : {0.005, 0.010, 0.020})
    for (bool crop : {false, true}) {
      PreprocessConfig pc;
      pc.leaf_m = leaf;
      if (crop) pc.roi = parse_roi("-0.6,0.6,-0.5,0.5,0.4,2.0");
      Preprocessor pre(pc);
      pre.learn(*clip[0].cloud);
      mmt::Histogram roi, floor, voxel, total;
      Cloud out;
      StageTimes t;
      for (int i = 0; i < frames; ++i) {
        pre.process(*clip[static_cast<std::size_t>(i) % clip.size()].cloud, out, t);
        roi.record(t.roi_ns);
        floor.record(t.floor_ns);
        voxel.record(t.voxel_ns);
        total.record(t.roi_ns + t.floor_ns + t.voxel_ns);
      }
      std::printf("%-8.0f %-5s %10.3f %10.3f %10.3f %10.3f %10.3f %8zu\n", leaf * 1e3, crop ? "yes" : "no",
                  roi.mean() * 1e-6, floor.mean() * 1e-6, voxel.mean() * 1e-6, total.mean() * 1e-6,
                  static_cast<double>(total.quantile(0.99)) * 1e-6, out.size());
    }

  const auto t0 = Clock::now();
  Preprocessor pre(PreprocessConfig{});
  pre.learn(*clip[0].cloud);
  const auto t1 = Clock::now();
  DetectionConfig dc;
  dc.expected_size = sc.box_size_m;
  const auto det = detect_box(*clip[0].cloud, pre.floor().floor(), pre.floor().cut_height_m(), dc);
  const auto t2 = Clock::now();
  std::printf("first frame: floor RANSAC (15 mm leaf) %.1f ms, detection %.1f ms (%s)\n", ms(t1 - t0), ms(t2 - t1),
              det ? det->describe().c_str() : "nothing found");
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return mmt::run_main("bench-preprocess", argc, argv, run); }
