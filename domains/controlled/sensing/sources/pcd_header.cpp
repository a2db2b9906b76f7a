#include "domains/controlled/sensing/sources/pcd_header.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cstring>
#include <exception>
#include <fstream>
#include <limits>
#include <map>

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>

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

// PCL 1.13's header reader does not stop at DATA: it goes on while lines are empty, comments or start with a
// header keyword, and obeys those. So the data must not begin with such lines (found by fuzz_pcd_file: a FIELDS
// line in an ascii body, COLUMNS at the start of a binary one). The first offending keyword, or empty.
std::string keyword_after_data(std::string_view rest) {
  static constexpr std::array<std::string_view, 11> kKeywords{"VERSION", "FIELDS", "COLUMNS", "SIZE", "TYPE",
                                                              "COUNT", "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS",
                                                              "DATA"};
  while (!rest.empty()) {
    const std::size_t nl = rest.find('\n');
    const std::string_view line = rest.substr(0, nl);
    rest = nl == std::string_view::npos ? std::string_view{} : rest.substr(nl + 1);
    if (line.empty()) continue;
    const auto t = tokens(line);
    if (t.empty()) return "";  // blanks only: PCL stops here
    std::string_view first = t.front();
    while (!first.empty() && first.back() == '\r') first.remove_suffix(1);
    if (!first.empty() && first.front() == '#') continue;
    for (const auto k : kKeywords)
      if (first.substr(0, k.size()) == k) return std::string(k);
    return "";
  }
  return "";
}

class HeaderParser {
 public:
  explicit HeaderParser(const std::string& name) : name_(name) {}

  [[noreturn]] void fail(const std::string& what) const {
    const std::string where = line_ > 0 ? " (line " + std::to_string(line_) + ")" : "";
    throw ConfigError(name_ + ": not a valid PCD file: " + what + where + "; re-record it or remove the frame");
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
      if (line.empty()) continue;
      if (line.back() == '\r') line.remove_suffix(1);
      for (const char ch : line)  // PCL's header reader went astray on NUL bytes even inside a comment
        if ((ch < ' ' && ch != '\t') || ch > '~') fail("a control or non-ASCII byte in the header");
      if (!line.empty() && line.front() == '#') continue;
      const auto t = tokens(line);
      if (t.empty()) fail("a line of only blanks (PCL 1.13 crashes on it)");  // found by fuzz_pcd_file
      const std::string key(t.front() == "COLUMNS" ? "FIELDS" : t.front());  // COLUMNS: the v0.5 name
      const std::vector<std::string_view> values(t.begin() + 1, t.end());
      if (++seen[key] > 1) fail(key + " appears twice");
      // PCL reads the lines in the format's order (SIZE needs FIELDS, TYPE needs SIZE...): so must a file.
      const auto rank = std::find(kOrder.begin(), kOrder.end(), key);
      if (rank != kOrder.end()) {
        if (rank - kOrder.begin() < last_rank_) fail(key + " comes after a line it must precede");
        last_rank_ = static_cast<int>(rank - kOrder.begin());
      }
      if (key == "VERSION") {
        if (values.size() != 1) fail("VERSION takes one value");
      } else if (key == "FIELDS") {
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
      if (seen[key] == 0) fail(std::string("no ") + key + " line");
    if (seen["HEIGHT"] == 0) h.height = 1;
    if (seen["COUNT"] == 0) h.counts.assign(h.fields.size(), 1);
    const std::size_t n = h.fields.size();
    if (h.sizes.size() != n || h.types.size() != n || h.counts.size() != n)
      fail(std::to_string(n) + " FIELDS but " + std::to_string(h.sizes.size()) + " SIZE, " +
           std::to_string(h.types.size()) + " TYPE and " + std::to_string(h.counts.size()) + " COUNT values");
    for (std::size_t i = 0; i < n; ++i)
      if (h.types[i] == 'F' && h.sizes[i] != 4 && h.sizes[i] != 8)
        fail("field '" + h.fields[i] + "' is F with SIZE " + std::to_string(h.sizes[i]) + " (floats are 4 or 8)");
    for (const char* axis : {"x", "y", "z"}) {  // what PointXYZ takes; anything else PCL would leave at 0
      const auto it = std::find(h.fields.begin(), h.fields.end(), axis);
      if (it == h.fields.end()) fail(std::string("no '") + axis + "' field");
      const auto i = static_cast<std::size_t>(it - h.fields.begin());
      if (h.types[i] != 'F' || h.sizes[i] != 4 || h.counts[i] != 1)
        fail(std::string("field '") + axis + "' is not one 4-byte float (TYPE F, SIZE 4, COUNT 1)");
    }
    if (h.height != 0 && h.width > kMaxPoints / h.height) fail("WIDTH x HEIGHT is too large");
    if (h.points == 0) fail("no points");
    if (h.width * h.height != h.points)
      fail("POINTS " + std::to_string(h.points) + " is not WIDTH x HEIGHT = " + std::to_string(h.width * h.height));
    h.point_step = 0;
    std::uint64_t values = 0;
    for (std::size_t i = 0; i < n; ++i) {
      h.point_step += static_cast<std::size_t>(h.sizes[i]) * h.counts[i];
      values += static_cast<std::uint64_t>(h.counts[i]);
    }
    // PCL sizes its buffer as a 32-bit POINTS x point step; beyond that it would wrap and overrun.
    if (h.points * h.point_step > std::numeric_limits<std::uint32_t>::max())
      fail("POINTS x the point size exceeds 4 GiB");
    h.values_per_point = values;
  }

  static constexpr std::array<const char*, 10> kOrder{"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                                      "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
  std::string name_;
  std::size_t line_ = 0;
  int last_rank_ = -1;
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
  if (const std::string k = keyword_after_data(std::string_view(head).substr(h.header_bytes)); !k.empty())
    throw ConfigError(name + ": not a valid PCD file: the data begins with a " + k +
                      " line, which PCL would read as header; re-record it or remove the frame");
  const auto truncated = [&](const std::string& what) {
    throw ConfigError(name + ": truncated PCD file: " + what + "; re-record it or remove the frame");
  };
  const std::uint64_t data_bytes = h.points * h.point_step;  // < 2^32: parse_pcd_header checked it
  // ascii: every number is at least one character and all but the last end in a separator.
  if (h.encoding == PcdEncoding::kAscii && file_size - h.header_bytes < 2 * h.points * h.values_per_point - 1)
    truncated("the header announces " + std::to_string(h.points) + " points of " +
              std::to_string(h.values_per_point) + " numbers, the file holds " +
              std::to_string(file_size - h.header_bytes) + " bytes of text");
  if (h.encoding == PcdEncoding::kBinary && file_size < h.header_bytes + data_bytes)
    truncated("the header announces " + std::to_string(data_bytes) + " bytes of points, the file holds " +
              std::to_string(file_size - h.header_bytes));
  if (h.encoding == PcdEncoding::kAscii) {
    // Only numbers belong there: PCL 1.13 reads header keywords met in an ascii body as header lines again
    // (fuzz_pcd_file: a FIELDS line there made it allocate terabytes).
    in.clear();
    in.seekg(static_cast<std::streamoff>(h.header_bytes));
    std::string chunk(64 * 1024, '\0');
    std::uint64_t offset = h.header_bytes;
    while (in.read(chunk.data(), static_cast<std::streamsize>(chunk.size())) || in.gcount() > 0) {
      const auto n = static_cast<std::size_t>(in.gcount());
      for (std::size_t i = 0; i < n; ++i)
        if (std::strchr("0123456789+-.eE \t\r\nnaifNAIF", chunk[i]) == nullptr || chunk[i] == '\0')
          throw ConfigError(name + ": not a valid PCD file: byte " + std::to_string(offset + i) +
                            " of the ascii data is not part of a number; re-record it or remove the frame");
      offset += n;
    }
  }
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

void read_pcd_cloud(const std::filesystem::path& file, const PcdHeader& checked, Cloud& out) {
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  pcl::PCDReader reader;
  int status = -1;
  try {
    status = reader.read(file.string(), blob, origin, orientation, version);
  } catch (const std::exception& e) {  // PCL's parser throws std::out_of_range on some bodies (fuzz_pcd_file)
    throw RuntimeError("cannot read " + file.string() + " as a PCD file (" + e.what() + ")");
  }
  if (status != 0) throw RuntimeError("cannot read " + file.string() + " as a PCD file");
  const std::uint64_t points = std::uint64_t{blob.width} * blob.height;
  if (points != checked.points || blob.data.size() != points * blob.point_step)
    throw RuntimeError(file.string() + ": PCL decoded " + std::to_string(points) + " points in " +
                       std::to_string(blob.data.size()) + " bytes, the header announces " +
                       std::to_string(checked.points) + " (corrupt data); remove the frame");
  pcl::fromPCLPointCloud2(blob, out);
  out.sensor_origin_ = origin;
  out.sensor_orientation_ = orientation;
}

}  // namespace mmt::controlled
