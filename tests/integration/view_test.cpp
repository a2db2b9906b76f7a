// --view and --screenshot of both executables: without a display they exit 2 and say so; under Xvfb the headless
// screenshot is a real picture (not blank) with the box drawn where the view's camera puts the object.
#include <gtest/gtest.h>
#include <png.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "tests/support/process.hpp"

namespace mmt::test {
namespace {

const std::string kXvfbRun = "/usr/bin/xvfb-run";

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, 3 bytes a pixel
  const std::uint8_t* at(int x, int y) const { return &rgb[(static_cast<std::size_t>(y) * width + x) * 3]; }
};

Image read_png(const std::string& path) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  Image img;
  if (!png_image_begin_read_from_file(&png, path.c_str())) return img;
  png.format = PNG_FORMAT_RGB;
  img.rgb.resize(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, img.rgb.data(), 0, nullptr)) return {};
  img.width = static_cast<int>(png.width);
  img.height = static_cast<int>(png.height);
  return img;
}

// Pixels of a colour class: how many, and where their centre is.
struct Blob {
  int count = 0;
  double x = 0, y = 0;
};

template <typename Pred>
Blob find(const Image& img, Pred is_colour) {
  Blob b;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (const std::uint8_t* p = img.at(x, y); is_colour(p[0], p[1], p[2])) {
        ++b.count;
        b.x += x;
        b.y += y;
      }
  if (b.count > 0) b.x /= b.count, b.y /= b.count;
  return b;
}

std::size_t distinct_colours(const Image& img) {
  std::set<std::uint32_t> colours;
  for (std::size_t i = 0; i + 2 < img.rgb.size(); i += 3)
    colours.insert(static_cast<std::uint32_t>(img.rgb[i]) << 16 | img.rgb[i + 1] << 8 | img.rgb[i + 2]);
  return colours.size();
}

std::vector<std::string> under_xvfb(std::vector<std::string> argv) {
  argv.insert(argv.begin(), {kXvfbRun, "-a", "-s", "-screen 0 1280x800x24"});
  return argv;
}

class ViewOptions : public ::testing::TestWithParam<std::string> {};

TEST_P(ViewOptions, ViewWithoutADisplayExitsTwoAndSaysSo) {
  const auto r = run_process({"/usr/bin/env", "-u", "DISPLAY", GetParam(), "--view", "--duration", "1"}, 20);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no X display"), std::string::npos) << r.output;
}

INSTANTIATE_TEST_SUITE_P(BothDomains, ViewOptions, ::testing::Values(MMT_CONTROLLED_BIN, MMT_MASTER_BIN));

TEST(View, ControlledScreenshotShowsTheModelOnTheTrueBox) {
  if (!std::filesystem::exists(kXvfbRun)) GTEST_SKIP() << "xvfb-run is not installed (Debian: xvfb)";
  const std::string dir = make_temp_dir("view-c");
  const auto c = run_process(under_xvfb({MMT_CONTROLLED_BIN, "--duration", "3", "--domain", "185", "--screenshot",
                                         dir + "/c.png", "--summary-json", dir + "/c.json"}),
                             60);
  ASSERT_EQ(c.exit_code, 0) << c.output;
  const Image img = read_png(dir + "/c.png");
  ASSERT_EQ(img.width, 640) << "the view is the depth camera's 640x480";
  ASSERT_EQ(img.height, 480);
  EXPECT_GT(distinct_colours(img), 20u) << "blank image";
  const auto view = read_json(dir + "/c.json")["view"];
  ASSERT_TRUE(view.contains("marker_px")) << view;  // the true box centre, projected by the view's camera
  // The model points (orange, unlit) sit on the box: their centre is the projected true centre.
  const Blob model = find(img, [](int r, int g, int b) { return r > 220 && g > 90 && g < 160 && b < 50; });
  EXPECT_GT(model.count, 300);
  EXPECT_NEAR(model.x, view["marker_px"][0].get<double>(), 15.0);
  EXPECT_NEAR(model.y, view["marker_px"][1].get<double>(), 15.0);
  // ... and the true box of the static scene is left of the image centre, near the middle row.
  EXPECT_LT(model.x, 320);
  EXPECT_NEAR(model.y, 240, 60);
}

TEST(View, MasterScreenshotShowsTheModelBox) {
  if (!std::filesystem::exists(kXvfbRun)) GTEST_SKIP() << "xvfb-run is not installed (Debian: xvfb)";
  const std::string dir = make_temp_dir("view-m");
  const std::string domain = "186";
  Process master(under_xvfb({MMT_MASTER_BIN, "--duration", "6", "--domain", domain, "--screenshot", dir + "/m.png",
                             "--summary-json", dir + "/m.json"}));
  EXPECT_TRUE(master.wait_until_running()) << master.output_so_far();
  const auto c = run_process({MMT_CONTROLLED_BIN, "--duration", "3", "--domain", domain}, 60);
  const auto m = master.wait(60);
  ASSERT_EQ(c.exit_code, 0) << c.output;
  ASSERT_EQ(m.exit_code, 0) << m.output;
  const Image img = read_png(dir + "/m.png");
  ASSERT_GT(img.width, 0) << m.output;
  EXPECT_GT(distinct_colours(img), 20u) << "blank image";
  const auto view = read_json(dir + "/m.json")["view"];
  ASSERT_TRUE(view.contains("marker_px")) << view;  // the model box centre, projected by the view's camera
  // The model box (orange, lit: only the hue is fixed) covers a large patch around its projected centre.
  const Blob box = find(img, [](int r, int g, int b) { return r > 150 && g < 0.75 * r && g > 0.25 * r && b < 0.2 * r; });
  EXPECT_GT(box.count, 5000);
  EXPECT_NEAR(box.x, view["marker_px"][0].get<double>(), 40.0);
  EXPECT_NEAR(box.y, view["marker_px"][1].get<double>(), 40.0);
}

}  // namespace
}  // namespace mmt::test
