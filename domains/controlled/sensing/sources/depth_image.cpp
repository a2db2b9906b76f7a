#include "domains/controlled/sensing/sources/depth_image.hpp"

#include <png.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include "common/error.hpp"

namespace mmt::controlled {
namespace {
struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

[[noreturn]] void on_png_error(png_structp png, png_const_charp message) {
  auto* what = static_cast<std::string*>(png_get_error_ptr(png));
  *what = message;
  png_longjmp(png, 1);
}
void on_png_warning(png_structp, png_const_charp) {}
}  // namespace

DepthImage depth_from_cloud(const Cloud& cloud, double scale) {
  if (!cloud.isOrganized()) throw ConfigError("a depth image needs an organised cloud");
  DepthImage d;
  d.width = static_cast<int>(cloud.width);
  d.height = static_cast<int>(cloud.height);
  d.pixels.resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float z = cloud[i].z;
    const double units = std::round(static_cast<double>(z) * scale);
    d.pixels[i] = std::isfinite(z) && z > 0.0f && units < 65535.0 ? static_cast<std::uint16_t>(units) : 0;
  }
  return d;
}

void cloud_from_depth(const DepthImage& depth, const Intrinsics& k, double scale, Cloud& out) {
  if (depth.width <= 0 || depth.height <= 0 ||
      depth.pixels.size() != static_cast<std::size_t>(depth.width) * static_cast<std::size_t>(depth.height))
    throw ConfigError("a depth image's pixels do not match its size");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto metres = [&](int u, int v) {
    const std::uint16_t raw = depth.pixels[static_cast<std::size_t>(v) * static_cast<std::size_t>(depth.width) +
                                           static_cast<std::size_t>(u)];
    return raw == 0 ? nan : static_cast<float>(raw / scale);
  };
  back_project_image(k, depth.width, depth.height, metres, out);
}

void write_depth_png(const std::filesystem::path& file, const DepthImage& d) {
  File f(std::fopen(file.c_str(), "wb"));
  if (!f) throw RuntimeError("cannot write " + file.string());
  std::string error;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, on_png_error, on_png_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, nullptr);
    throw RuntimeError("libpng: out of memory writing " + file.string());
  }
  std::vector<png_bytep> rows(static_cast<std::size_t>(d.height));
  std::vector<std::uint16_t> swapped(d.pixels.size());  // PNG stores 16-bit samples big-endian
  for (std::size_t i = 0; i < d.pixels.size(); ++i)
    swapped[i] = static_cast<std::uint16_t>((d.pixels[i] >> 8) | (d.pixels[i] << 8));
  for (int v = 0; v < d.height; ++v)
    rows[static_cast<std::size_t>(v)] =
        reinterpret_cast<png_bytep>(swapped.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(d.width));
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw RuntimeError("cannot write " + file.string() + ": " + error);
  }
  png_init_io(png, f.get());
  png_set_IHDR(png, info, static_cast<png_uint_32>(d.width), static_cast<png_uint_32>(d.height), 16,
               PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 3);  // the recorder keeps pace at 30 Hz; level 3 is within 5 % of level 9
  png_write_info(png, info);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fflush(f.get()) != 0) throw RuntimeError("cannot write " + file.string());
}

DepthImage read_depth_png(const std::filesystem::path& file) {
  File f(std::fopen(file.c_str(), "rb"));
  if (!f) throw ConfigError("cannot read " + file.string());
  std::string error;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &error, on_png_error, on_png_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    throw RuntimeError("libpng: out of memory reading " + file.string());
  }
  DepthImage d;
  std::vector<png_bytep> rows;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw ConfigError(file.string() + ": not a readable PNG (" + error + ")");
  }
  png_init_io(png, f.get());
  png_read_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
  if (png_get_bit_depth(png, info) != 16 || png_get_color_type(png, info) != PNG_COLOR_TYPE_GRAY ||
      w == 0 || h == 0 || w > 8192 || h > 8192) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw ConfigError(file.string() + ": a depth frame must be a 16-bit grayscale PNG of at most 8192 x 8192");
  }
  d.width = static_cast<int>(w);
  d.height = static_cast<int>(h);
  d.pixels.resize(static_cast<std::size_t>(w) * h);
  rows.resize(h);
  for (png_uint_32 v = 0; v < h; ++v) rows[v] = reinterpret_cast<png_bytep>(d.pixels.data() + static_cast<std::size_t>(v) * w);
  png_set_swap(png);  // big-endian samples to the host's order
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return d;
}

}  // namespace mmt::controlled
