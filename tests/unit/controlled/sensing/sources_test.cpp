#include <dlfcn.h>
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>

#include <cstdlib>
#include <fstream>
#include <functional>

#include "common/error.hpp"
#include "tests/support/expect_error.hpp"
#include "domains/controlled/sensing/sources/freenect_source.hpp"
#include "domains/controlled/sensing/sources/kinect_depth.hpp"
#include "domains/controlled/sensing/sources/openni_source.hpp"
#include "domains/controlled/sensing/sources/pcd_header.hpp"
#include "domains/controlled/sensing/sources/depth_image.hpp"
#include "domains/controlled/sensing/sources/pcd_sequence.hpp"
#include "domains/controlled/sim/synthetic_source.hpp"
#include "tests/support/process.hpp"

namespace mmt::controlled {
namespace {

namespace fs = std::filesystem;

SyntheticConfig translating() {
  SyntheticConfig c;
  c.scenario = Scenario::Translate;
  c.hold_s = 0.0;
  return c;
}

// Frames stamped 1/30 s apart from 1 s, as the acquisition stamps them.
void record(const fs::path& dir, int frames, const SyntheticConfig& config = translating()) {
  SyntheticSource source(config);
  Recorder rec(dir, source.intrinsics());
  for (int i = 0; i < frames; ++i) {
    Frame f = *source.next();
    f.capture_ns = 1'000'000'000 + i * 33'333'333;
    rec.write(f);
  }
}

// The older layout: binary PCD frames (still read).
void record_pcd(const fs::path& dir, int frames) {
  SyntheticSource source(translating());
  for (int i = 0; i < frames; ++i)
    pcl::io::savePCDFileBinary((dir / pcd_frame_name(static_cast<std::uint64_t>(i))).string(), *source.next()->cloud);
}

// A recording is 16-bit depth PNGs (0.2 mm steps), the capture stamps and the truth: the replay gives the same
// clouds to 0.1 mm, frames spaced as they were captured, and at most 1 MB a frame on disk.
TEST(PcdSequence, RecordThenReplayGivesTheSameCloudsStampsAndTruth) {
  const fs::path dir = test::make_temp_dir("pcd-roundtrip");
  record(dir, 4);
  EXPECT_TRUE(fs::exists(dir / png_frame_name(3)));
  EXPECT_LE(fs::file_size(dir / png_frame_name(0)), 1'000'000u);
  SyntheticSource reference(translating());
  PcdSource replay(PcdSourceConfig{dir});
  EXPECT_EQ(replay.frame_count(), 4u);
  Nanos first = 0;
  for (int i = 0; i < 4; ++i) {
    const auto want = reference.next();
    const auto got = replay.next();
    ASSERT_TRUE(got.has_value());
    ASSERT_EQ(got->cloud->width, 640u);
    ASSERT_EQ(got->cloud->height, 480u);
    if (i == 0) first = got->capture_ns;
    EXPECT_EQ(got->capture_ns - first, i * 33'333'333LL);
    int compared = 0;
    for (std::size_t k = 0; k < want->cloud->size(); k += 97) {
      const auto& a = (*want->cloud)[k];
      const auto& b = (*got->cloud)[k];
      if (std::isnan(a.z)) {
        EXPECT_TRUE(std::isnan(b.z));
        continue;
      }
      constexpr float kHalfStep = 0.5f / 5000.0f + 2e-6f;  // half a 0.2 mm step, plus float rounding
      EXPECT_NEAR(a.z, b.z, kHalfStep);
      EXPECT_NEAR(a.x, b.x, kHalfStep);
      EXPECT_NEAR(a.y, b.y, kHalfStep);
      ++compared;
    }
    EXPECT_GT(compared, 100);
    ASSERT_TRUE(got->truth_in_sensor.has_value());
    EXPECT_LT(translation_distance(*got->truth_in_sensor, *want->truth_in_sensor), 1e-6);
    EXPECT_LT(rotation_angle(*got->truth_in_sensor, *want->truth_in_sensor), 1e-6);
  }
  EXPECT_FALSE(replay.next().has_value()) << "a recording ends";
}

TEST(PcdSequence, ReadsAsciiCompressedAndUnorganizedFramesWithIntrinsics) {
  const fs::path dir = test::make_temp_dir("pcd-formats");
  const Frame f = SyntheticScene(SyntheticConfig{}).render(0);
  Cloud sparse;
  for (const auto& p : f.cloud->points)
    if (std::isfinite(p.z)) sparse.push_back(p);
  pcl::io::savePCDFileASCII((dir / pcd_frame_name(0)).string(), *f.cloud);
  pcl::io::savePCDFileBinaryCompressed((dir / pcd_frame_name(1)).string(), *f.cloud);
  pcl::io::savePCDFileBinary((dir / pcd_frame_name(2)).string(), sparse);
  Intrinsics k;
  k.fx = 580.0;
  k.fps = 15.0;
  write_intrinsics_json(dir / "intrinsics.json", k);
  PcdSource src(PcdSourceConfig{dir});
  EXPECT_DOUBLE_EQ(src.intrinsics().fx, 580.0);
  EXPECT_DOUBLE_EQ(src.intrinsics().fps, 15.0);
  EXPECT_EQ(src.next()->cloud->size(), 640u * 480u);
  EXPECT_EQ(src.next()->cloud->size(), 640u * 480u);
  const auto third = src.next();
  EXPECT_EQ(third->cloud->height, 1u);
  EXPECT_EQ(third->cloud->size(), sparse.size());
  EXPECT_FALSE(third->truth_in_sensor.has_value());
}

TEST(PcdSequence, TruthFileWithAnotherFrameCountIsAConfigError) {
  const fs::path dir = test::make_temp_dir("pcd-mismatch");
  record(dir, 3);
  std::ofstream(dir / "ground_truth.motion", std::ios::app) << motion_line(Pose{}) << "\n";
  try {
    PcdSource src(PcdSourceConfig{dir});
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("ground_truth.motion has 4 entries for 3 frames"), std::string::npos) << e.what();
  }
}

TEST(PcdSequence, MissingDirectoryGapsAndBadMotionLinesAreConfigErrors) {
  EXPECT_THROW(PcdSource(PcdSourceConfig{"/nonexistent/dir"}), ConfigError);
  const fs::path empty = test::make_temp_dir("pcd-empty");
  EXPECT_THROW(PcdSource(PcdSourceConfig{empty}), ConfigError);
  const fs::path gap = test::make_temp_dir("pcd-gap");
  record(gap, 3);
  fs::remove(gap / png_frame_name(1));
  fs::remove(gap / "ground_truth.motion");
  fs::remove(gap / "frames.csv");
  EXPECT_THROW(PcdSource(PcdSourceConfig{gap}), ConfigError);
  const fs::path bad = test::make_temp_dir("pcd-badmotion");
  std::ofstream(bad / "m.motion") << "1 0 0 0 0 1 0 0 0 0 1\n";  // 11 numbers
  EXPECT_THROW(read_motion_file(bad / "m.motion"), ConfigError);
  std::ofstream(bad / "r.motion") << "2 0 0 0 0 1 0 0 0 0 1 0\n";  // not a rotation
  EXPECT_THROW(read_motion_file(bad / "r.motion"), ConfigError);
}

using test::expect_config_error;

// Once random bytes in a frame crashed PCL's reader (segfault): now the recording is refused before the run,
// naming the frame and what is wrong with it.
TEST(PcdSequence, CorruptOrTruncatedFrameIsAConfigErrorNamingIt) {
  const fs::path dir = test::make_temp_dir("pcd-corrupt");
  record_pcd(dir, 3);
  const fs::path frame = dir / pcd_frame_name(1);
  const auto size = fs::file_size(frame);
  fs::resize_file(frame, size / 2);
  expect_config_error([&] { PcdSource src(PcdSourceConfig{dir}); }, frame.string() + ": truncated PCD file");
  std::ofstream(frame, std::ios::binary | std::ios::trunc) << std::string(3000, '\x9c');
  expect_config_error([&] { PcdSource src(PcdSourceConfig{dir}); }, frame.string() + ": not a valid PCD file");
}

TEST(PcdHeader, AsciiFileShorterThanItsPointsIsTruncated) {
  const fs::path dir = test::make_temp_dir("pcd-ascii");
  const std::string header =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1000\nHEIGHT 1\nPOINTS 1000\nDATA ascii\n";
  std::ofstream(dir / "short.pcd") << header << "0.1 0.2 0.3\n";
  expect_config_error([&] { check_pcd_file(dir / "short.pcd"); }, "truncated PCD file");
  std::ofstream full(dir / "full.pcd");
  full << header;
  for (int i = 0; i < 1000; ++i) full << "1 2 3\n";
  full.close();
  EXPECT_EQ(check_pcd_file(dir / "full.pcd").points, 1000u);
  std::ofstream(dir / "binary.pcd") << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\n"
                                      "HEIGHT 1\nPOINTS 1\nDATA binary\n\n#\nCOLUMNS"
                                   << std::string(5, '\0');  // 12 bytes of "point"; PCL would re-read COLUMNS
  expect_config_error([&] { check_pcd_file(dir / "binary.pcd"); }, "the data begins with a COLUMNS line");
  // A header keyword in the data (PCL 1.13 reads it as a header line again: found by fuzzing).
  std::ofstream(dir / "keyword.pcd") << header << std::string(6000, '1') << "\nFIELDS x y z\n";
  expect_config_error([&] { check_pcd_file(dir / "keyword.pcd"); }, "of the ascii data is not part of a number");
}

TEST(PcdHeader, AcceptsEveryEncodingPclWrites) {
  const fs::path dir = test::make_temp_dir("pcd-encodings");
  pcl::PointCloud<pcl::PointXYZ> cloud(4, 3, pcl::PointXYZ(0.1f, 0.2f, 0.3f));
  pcl::io::savePCDFileASCII((dir / "a.pcd").string(), cloud);
  pcl::io::savePCDFileBinary((dir / "b.pcd").string(), cloud);
  pcl::io::savePCDFileBinaryCompressed((dir / "c.pcd").string(), cloud);
  for (const char* name : {"a.pcd", "b.pcd", "c.pcd"}) {
    const PcdHeader h = check_pcd_file(dir / name);
    EXPECT_EQ(h.points, 12u) << name;
    EXPECT_EQ(h.width, 4u);
    EXPECT_EQ(h.height, 3u);
    EXPECT_EQ(h.point_step, 12u);  // PointXYZ is saved as x y z, 4-byte floats
  }
  EXPECT_EQ(check_pcd_file(dir / "c.pcd").encoding, PcdEncoding::kBinaryCompressed);
}

TEST(PcdHeader, RejectsHeadersThatDisagreeWithThemselves) {
  const std::string fields = "VERSION 0.7\nFIELDS x y z\n";
  const std::string rest = "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n";
  const std::string good_types = "SIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  EXPECT_EQ(parse_pcd_header(fields + good_types + rest, "h").points, 2u);
  const std::vector<std::pair<std::string, std::string>> bad{
      {fields + "SIZE 4 4\nTYPE F F F\n" + rest, "3 FIELDS but 2 SIZE"},
      {fields + "SIZE 4 4 3\nTYPE F F F\n" + rest, "SIZE 3 is not 1, 2, 4 or 8"},
      {fields + "SIZE 4 4 4\nTYPE F F Q\n" + rest, "TYPE 'Q'"},
      {fields + "SIZE 4 4 2\nTYPE F F F\n" + rest, "floats are 4 or 8"},
      {fields + good_types + "WIDTH 2\nHEIGHT 1\nPOINTS 3\nDATA ascii\n", "POINTS 3 is not WIDTH x HEIGHT = 2"},
      {fields + good_types + "WIDTH -2\nPOINTS 2\nDATA ascii\n", "WIDTH value '-2'"},
      {fields + good_types + "WIDTH 2\nPOINTS 2\nDATA lzma\n", "DATA 'lzma'"},
      {fields + good_types + "WIDTH 2\nPOINTS 2\n", "no DATA line"},
      {fields + good_types + "WIDTH 2\nWIDTH 2\nPOINTS 2\nDATA ascii\n", "WIDTH appears twice"},
      {"VERSION 0.7\nFIELDS x y rgb\n" + good_types + rest, "no 'z' field"},
      {fields + good_types + "WIDTH 0\nPOINTS 0\nDATA ascii\n", "no points"},
      {std::string("\x89PNG\r\n\x1a\n"), "a control or non-ASCII byte"},
      {"VERSION 0.7\nSIZE 4 4 4\nFIELDS x y z\nTYPE F F F\n" + rest, "FIELDS comes after a line it must precede"},
      {fields + "SIZE 8 4 4\nTYPE F F F\n" + rest, "field 'x' is not one 4-byte float"},
      {"\r\n" + fields + good_types + rest, "a line of only blanks"},  // PCL 1.13 segfaulted on it (fuzzing)
      {fields + "   \n" + good_types + rest, "a line of only blanks"},
      {std::string("# \0\0 x\n", 8) + fields + good_types + rest, "a control or non-ASCII byte"},  // fuzzing
      {"VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nWIDTH 268435456\nHEIGHT 1\n"
       "POINTS 268435456\nDATA ascii\n",
       "exceeds 4 GiB"},  // 16-byte points: PCL's 32-bit buffer size would wrap to 0
  };
  for (const auto& [text, fragment] : bad)
    expect_config_error([&] { parse_pcd_header(text, "h"); }, fragment);
}

TEST(PcdSequence, MotionLinesAreRowMajorRotationThenTranslation) {
  Pose p;
  p.position = {0.1, -0.2, 0.9};
  p.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 2, 3).normalized()));
  const fs::path dir = test::make_temp_dir("motion");
  std::ofstream(dir / "gt.motion") << motion_line(p) << "\n";
  std::istringstream fields(motion_line(p));
  std::array<double, 12> v{};
  for (double& x : v) fields >> x;
  EXPECT_NEAR(v[3], 0.1, 1e-9);   // t sits at the end of each row
  EXPECT_NEAR(v[7], -0.2, 1e-9);
  EXPECT_NEAR(v[11], 0.9, 1e-9);
  EXPECT_NEAR(v[1], p.orientation.toRotationMatrix()(0, 1), 1e-9);
  const auto back = read_motion_file(dir / "gt.motion");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_LT(translation_distance(back[0], p), 1e-9);
  EXPECT_LT(rotation_angle(back[0], p), 1e-7);
}

TEST(PcdSequence, CorruptDepthImageOrBadStampsAreConfigErrorsNamingTheFile) {
  const fs::path dir = test::make_temp_dir("png-corrupt");
  record(dir, 2);
  const fs::path frame = dir / png_frame_name(1);
  fs::resize_file(frame, fs::file_size(frame) / 2);
  PcdSource src(PcdSourceConfig{dir});
  ASSERT_TRUE(src.next().has_value());
  expect_config_error([&] { (void)src.next(); }, frame.string() + ": not a readable PNG");
  std::ofstream(dir / "frames.csv") << "frame,capture_ns\n0,2000\n1,1000\n";  // goes back in time
  expect_config_error([&] { PcdSource s2(PcdSourceConfig{dir}); }, (dir / "frames.csv").string() + " line 3");
}

TEST(DepthImage, CloudToDepthAndBackIsThePinholeModelAndRefusesUnorganisedClouds) {
  Intrinsics k;
  Cloud organised(4, 2);
  for (std::size_t i = 0; i < organised.size(); ++i) {
    const int u = static_cast<int>(i % 4), v = static_cast<int>(i / 4);
    const float z = 0.5f + 0.25f * static_cast<float>(i);
    organised[i] = {static_cast<float>((u - k.cx) / k.fx) * z, static_cast<float>((v - k.cy) / k.fy) * z, z};
  }
  organised[3].z = std::numeric_limits<float>::quiet_NaN();
  const DepthImage d = depth_from_cloud(organised);
  EXPECT_EQ(d.pixels[0], 2500);  // 0.5 m at 5000 per metre
  EXPECT_EQ(d.pixels[3], 0);     // no reading
  Cloud back;
  cloud_from_depth(d, k, kDepthScalePerMetre, back);
  ASSERT_EQ(back.width, 4u);
  ASSERT_EQ(back.height, 2u);
  EXPECT_TRUE(std::isnan(back[3].z));
  EXPECT_NEAR(back[5].x, organised[5].x, 1e-6f);
  EXPECT_NEAR(back[5].z, organised[5].z, 1e-6f);
  Cloud sparse;
  sparse.push_back({0.0f, 0.0f, 1.0f});
  EXPECT_THROW(depth_from_cloud(sparse), ConfigError);
}

// The one back-projection every organised cloud comes from (recordings, OpenNI2, libfreenect): the pinhole model
// per pixel, NaN where the depth is, and the cloud's storage kept when the size is the same.
TEST(DepthImage, BackProjectingAnImageIsThePinholeModelPerPixel) {
  Intrinsics k;
  const auto metres = [](int u, int v) {
    return u == 1 && v == 1 ? std::numeric_limits<float>::quiet_NaN() : 1.0f + 0.1f * static_cast<float>(u + 3 * v);
  };
  Cloud c;
  back_project_image(k, 3, 2, metres, c);
  ASSERT_EQ(c.width, 3u);
  ASSERT_EQ(c.height, 2u);
  EXPECT_FALSE(c.is_dense);
  const float z = metres(2, 1);
  EXPECT_EQ(c[5].x, static_cast<float>((2 - k.cx) / k.fx) * z);
  EXPECT_EQ(c[5].y, static_cast<float>((1 - k.cy) / k.fy) * z);
  EXPECT_EQ(c[5].z, z);
  EXPECT_TRUE(std::isnan(c[4].x) && std::isnan(c[4].y) && std::isnan(c[4].z));
  const pcl::PointXYZ* storage = c.points.data();
  back_project_image(k, 3, 2, metres, c);
  EXPECT_EQ(c.points.data(), storage);
}

TEST(PcdSequence, ARecorderThatWroteNothingLeavesNoHalfRecording) {
  const fs::path dir = fs::path(test::make_temp_dir("pcd-nothing")) / "rec";
  { Recorder rec(dir, Intrinsics{}); }
  EXPECT_FALSE(fs::exists(dir));
  const fs::path kept = test::make_temp_dir("pcd-kept");  // a folder the user made stays, empty
  { Recorder rec(kept, Intrinsics{}); }
  EXPECT_TRUE(fs::is_directory(kept));
  EXPECT_FALSE(fs::exists(kept / "intrinsics.json"));
}

TEST(PcdSequence, RecorderRefusesADirectoryThatHoldsARecording) {
  const fs::path dir = test::make_temp_dir("pcd-twice");
  record(dir, 1);
  EXPECT_THROW(Recorder(dir, Intrinsics{}), ConfigError);
}

TEST(KinectDepth, RawCodesRoundTripWithinOneDisparityStep) {
  for (double z : {0.5, 1.0, 2.0, 4.0}) {
    const float back = kinect::raw_to_metres(kinect::metres_to_raw(z));
    EXPECT_NEAR(back, z, 0.6 * 3.1e-3 * z * z) << z;  // half a code step, ≈ 1.55e-3·z²
  }
  EXPECT_TRUE(std::isnan(kinect::raw_to_metres(kinect::kNoReturn)));
  EXPECT_EQ(kinect::metres_to_raw(std::nan("")), kinect::kNoReturn);
  EXPECT_EQ(kinect::metres_to_raw(0.1), kinect::kNoReturn);  // nearer than the Kinect sees
}

TEST(OpenNiSource, WithoutADeviceIsAConfigErrorWithOpenNisReason) {
  try {
    OpenNiSource src(OpenNiConfig{});
    GTEST_SKIP() << "an OpenNI2 device is connected";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no devices found"), std::string::npos) << e.what();
  }
  try {
    OpenNiSource src(OpenNiConfig{"/nonexistent/recording.oni"});
    FAIL() << "a missing .oni file must not open";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/recording.oni"), std::string::npos) << e.what();
  }
}

// fakenect (libfreenect's replay library, same soname) exports these; the real libfreenect does not.
bool under_fakenect() { return dlsym(RTLD_DEFAULT, "sleep_highres") != nullptr; }

TEST(FreenectSource, WithoutAKinectIsAConfigError) {
  if (under_fakenect()) GTEST_SKIP() << "running under fakenect";
  try {
    FreenectSource src(FreenectConfig{});
    GTEST_SKIP() << "a Kinect is connected";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("Kinect"), std::string::npos) << e.what();
  }
}

// Child half of the next test: only meaningful inside the process it starts (fakenect preloaded).
TEST(FreenectSource, ChildReplaysTheFakenectDump) {
  const char* out = std::getenv("MMT_FAKENECT_OUT");
  if (out == nullptr || !under_fakenect()) GTEST_SKIP() << "started by FakenectDumpReplaysThroughLibfreenect";
  FreenectSource src(FreenectConfig{});
  SyntheticSource reference(translating());
  std::ofstream report(out);
  for (int i = 0; i < 5; ++i) {
    const auto got = src.next();
    const auto want = reference.next();
    ASSERT_TRUE(got.has_value());
    double worst = 0;
    std::size_t valid = 0, compared = 0;
    for (std::size_t k = 0; k < got->cloud->size(); ++k) {
      const auto& a = (*want->cloud)[k];
      const auto& b = (*got->cloud)[k];
      if (std::isnan(a.z) || std::isnan(b.z)) continue;
      ++compared;
      const double err = (a.getVector3fMap() - b.getVector3fMap()).norm();
      worst = std::max(worst, err / (a.z * a.z));
      valid += err < 4e-3 * a.z * a.z;
    }
    report << compared << " " << valid << " " << worst << "\n";
  }
}

TEST(FreenectSource, FakenectDumpReplaysThroughLibfreenect) {
  const fs::path fakenect = "/usr/lib/x86_64-linux-gnu/fakenect";
  if (!fs::exists(fakenect / "libfreenect.so.0.5")) GTEST_SKIP() << "libfreenect0.5's fakenect is not installed";
  const fs::path dir = test::make_temp_dir("fakenect");
  SyntheticSource synthetic(translating());
  write_fakenect_dump(dir / "dump", synthetic, 5);
  const auto r = test::run_process(
      {fs::read_symlink("/proc/self/exe").string(), "--gtest_filter=FreenectSource.ChildReplaysTheFakenectDump"}, 60,
      {"LD_LIBRARY_PATH=" + fakenect.string(), "FAKENECT_PATH=" + (dir / "dump").string(),
       "MMT_FAKENECT_OUT=" + (dir / "report.txt").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream report(dir / "report.txt");
  int frames = 0;
  std::size_t compared = 0, valid = 0;
  double worst = 0;
  while (report >> compared >> valid >> worst) {
    ++frames;
    EXPECT_GT(compared, 200000u) << "frame " << frames;
    // Re-quantising to the Kinect's codes moves a point by at most about one code step (≈ 3.1e-3·z²).
    EXPECT_EQ(valid, compared) << "frame " << frames << ", worst " << worst << "·z²";
  }
  EXPECT_EQ(frames, 5) << r.output;
}

}  // namespace
}  // namespace mmt::controlled
