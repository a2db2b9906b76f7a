#include "domains/controlled/sources/pcd_header.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>

#include "common/error.hpp"

namespace mmt::controlled {
namespace {

constexpr std::size_t kMaxFields = 64;
constexpr std::uint64_t kMaxCount = 1u << 20;       // elements of one field
constexpr std::uint64_t kMaxPoints = 1ull << 28;    // 268 M points: far beyond any depth camera
constexpr std::size_t kMaxHeaderBytes = 64 * 1024;  // where the DATA line must have come

std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

class HeaderParser {
 public:
  explicit HeaderParser(const std::string& name) : name_(name) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw ConfigError(name_ + ": not a valid PCD file: " + what + (line_ > 0 ? " (line " + std::to_string(line_) + ")" : "") +
                      "; re-record it or remove the frame");
  }

  std::uint64_t number(std::string_view t, const char* key, std::uint64_t min, std::uint64_t max) const {
    std::uint64_t v = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || end != t.data() + t.size() || v < min || v > max)
      fail(std::string(key) + " value '" + std::string(t) + "' is not an integer in [" + std::to_string(min) + ", " +
           std::to_string(max) + "]");
    return v;
  }

  PcdHeader parse(std::string_view bytes) {
    PcdHeader h;
    std::map<std::string, int> seen;
    std::size_t pos = 0;
    while (true) {
      if (pos >= bytes.size() || pos > kMaxHeaderBytes) {
        line_ = 0;
        fail("no DATA line in the first " + std::to_string(std::min(bytes.size(), kMaxHeaderBytes)) + " bytes");
      }
      const std::size_t nl = bytes.find('\n', pos);
      if (nl == std::string_view::npos) {
        line_ = 0;
        fail("the header ends without a DATA line");
      }
      std::string_view line = bytes.substr(pos, nl - pos);
      pos = nl + 1;
      ++line_;
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      if (line.empty() || line.front() == '#') continue;
      const auto t = tokens(line);
      if (t.empty()) continue;
      const std::string key(t.front());
      const std::vector<std::string_view> values(t.begin() + 1, t.end());
      if (++seen[key] > 1) fail(key + " appears twice");
      if (key == "VERSION") {
        if (values.size() != 1) fail("VERSION takes one value");
      } else if (key == "FIELDS" || key == "COLUMNS") {
        if (values.empty() || values.size() > kMaxFields)
          fail("FIELDS needs 1 to " + std::to_string(kMaxFields) + " names");
        for (const auto v : values) h.fields.emplace_back(v);
      } else if (key == "SIZE") {
        for (const auto v : values) h.sizes.push_back(static_cast<int>(number(v, "SIZE", 1, 8)));
        for (const int s : h.sizes)
          if (s != 1 && s != 2 && s != 4 && s != 8) fail("SIZE " + std::to_string(s) + " is not 1, 2, 4 or 8");
      } else if (key == "TYPE") {
        for (const auto v : values) {
          if (v.size() != 1 || (v[0] != 'I' && v[0] != 'U' && v[0] != 'F'))
            fail("TYPE '" + std::string(v) + "' is not I, U or F");
          h.types.push_back(v[0]);
        }
      } else if (key == "COUNT") {
        for (const auto v : values) h.counts.push_back(static_cast<int>(number(v, "COUNT", 1, kMaxCount)));
      } else if (key == "WIDTH") {
        if (values.size() != 1) fail("WIDTH takes one value");
        h.width = number(values[0], "WIDTH", 0, kMaxPoints);
      } else if (key == "HEIGHT") {
        if (values.size() != 1) fail("HEIGHT takes one value");
        h.height = number(values[0], "HEIGHT", 0, kMaxPoints);
      } else if (key == "VIEWPOINT") {
        if (values.size() != 7) fail("VIEWPOINT takes 7 numbers");
      } else if (key == "POINTS") {
        if (values.size() != 1) fail("POINTS takes one value");
        h.points = number(values[0], "POINTS", 0, kMaxPoints);
      } else if (key == "DATA") {
        if (values.size() != 1) fail("DATA takes one value");
        if (values[0] == "ascii") h.encoding = PcdEncoding::kAscii;
        else if (values[0] == "binary") h.encoding = PcdEncoding::kBinary;
        else if (values[0] == "binary_compressed") h.encoding = PcdEncoding::kBinaryCompressed;
        else fail("DATA '" + std::string(values[0]) + "' is not ascii, binary or binary_compressed");
        h.header_bytes = pos;
        break;
      } else {
        fail("unknown header line '" + key + "'");
      }
    }
    line_ = 0;
    check(h, seen);
    return h;
  }

 private:
  void check(PcdHeader& h, std::map<std::string, int>& seen) const {
    for (const char* key : {"FIELDS", "SIZE", "TYPE", "WIDTH", "POINTS"})
      if (seen[key] == 0 && !(std::strcmp(key, "FIELDS") == 0 && seen["COLUMNS"] > 0))
        fail(std::string("no ") + key + " line");
    if (seen["HEIGHT"] == 0) h.height = 1;
    if (seen["COUNT"] == 0) h.counts.assign(h.fields.size(), 1);
    const std::size_t n = h.fields.size();
    if (h.sizes.size() != n || h.types.size() != n || h.counts.size() != n)
      fail(std::to_string(n) + " FIELDS but " + std::to_string(h.sizes.size()) + " SIZE, " +
           std::to_string(h.types.size()) + " TYPE and " + std::to_string(h.counts.size()) + " COUNT values");
    for (std::size_t i = 0; i < n; ++i)
      if (h.types[i] == 'F' && h.sizes[i] != 4 && h.sizes[i] != 8)
        fail("field '" + h.fields[i] + "' is F with SIZE " + std::to_string(h.sizes[i]) + " (floats are 4 or 8)");
    for (const char* axis : {"x", "y", "z"})
      if (std::find(h.fields.begin(), h.fields.end(), axis) == h.fields.end())
        fail(std::string("no '") + axis + "' field");
    if (h.height != 0 && h.width > kMaxPoints / h.height) fail("WIDTH x HEIGHT is too large");
    if (h.points == 0) fail("no points");
    if (h.width * h.height != h.points)
      fail("POINTS " + std::to_string(h.points) + " is not WIDTH x HEIGHT = " + std::to_string(h.width * h.height));
    h.point_step = 0;
    for (std::size_t i = 0; i < n; ++i) h.point_step += static_cast<std::size_t>(h.sizes[i]) * h.counts[i];
  }

  std::string name_;
  std::size_t line_ = 0;
};

}  // namespace

PcdHeader parse_pcd_header(std::string_view bytes, const std::string& name) { return HeaderParser(name).parse(bytes); }

PcdHeader check_pcd_file(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::error_code ec;
  const std::uint64_t file_size = std::filesystem::file_size(file, ec);
  if (ec) throw ConfigError(name + ": cannot read it (" + ec.message() + ")");
  std::ifstream in(file, std::ios::binary);
  std::string head(static_cast<std::size_t>(std::min<std::uint64_t>(file_size, kMaxHeaderBytes + 1)), '\0');
  if (!in.read(head.data(), static_cast<std::streamsize>(head.size())))
    throw ConfigError(name + ": cannot read it");
  const PcdHeader h = parse_pcd_header(head, name);
  const auto truncated = [&](const std::string& what) {
    throw ConfigError(name + ": truncated PCD file: " + what + "; re-record it or remove the frame");
  };
  const std::uint64_t data_bytes = h.points * h.point_step;  // bounded: kMaxPoints x (64 x 8 x kMaxCount) < 2^64
  if (h.encoding == PcdEncoding::kBinary && file_size < h.header_bytes + data_bytes)
    truncated("the header announces " + std::to_string(data_bytes) + " bytes of points, the file holds " +
              std::to_string(file_size - h.header_bytes));
  if (h.encoding == PcdEncoding::kBinaryCompressed) {
    std::array<std::uint32_t, 2> sizes{};  // compressed, uncompressed (little-endian, as PCL writes them)
    if (file_size < h.header_bytes + sizeof(sizes)) truncated("no compressed-size words after the header");
    in.clear();
    in.seekg(static_cast<std::streamoff>(h.header_bytes));
    if (!in.read(reinterpret_cast<char*>(sizes.data()), sizeof(sizes))) truncated("cannot read the size words");
    if (sizes[1] != data_bytes)
      throw ConfigError(name + ": not a valid PCD file: the compressed block unpacks to " + std::to_string(sizes[1]) +
                        " bytes, the header announces " + std::to_string(data_bytes) +
                        "; re-record it or remove the frame");
    if (file_size < h.header_bytes + sizeof(sizes) + sizes[0])
      truncated("the compressed block is " + std::to_string(sizes[0]) + " bytes, the file holds " +
                std::to_string(file_size - h.header_bytes - sizeof(sizes)));
  }
  return h;
}

}  // namespace mmt::controlled
