#include "domains/controlled/sensing/mesh_file.hpp"

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <vector>

#include "common/error.hpp"

namespace mmt::controlled {
namespace {

// The first fault found, in words; unwinds the checks below to ply_fault/obj_fault, which return its text.
struct Fault : std::runtime_error {
  using std::runtime_error::runtime_error;
};

[[noreturn]] void fail(const std::string& what) { throw Fault(what); }

std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t from = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > from) out.push_back(line.substr(from, i - from));
  }
  return out;
}

// Splits `bytes` into lines (without "\n" or "\r\n"), the last one without a newline included.
class Lines {
 public:
  explicit Lines(std::string_view bytes, std::size_t from = 0) : bytes_(bytes), pos_(from) {}
  bool next(std::string_view& line) {
    if (pos_ >= bytes_.size()) return false;
    const std::size_t nl = std::min(bytes_.find('\n', pos_), bytes_.size());
    line = bytes_.substr(pos_, nl - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = nl + 1;
    ++number_;
    return true;
  }
  std::size_t position() const { return std::min(pos_, bytes_.size()); }
  std::size_t number() const { return number_; }

 private:
  std::string_view bytes_;
  std::size_t pos_;
  std::size_t number_ = 0;
};

bool parse_int(std::string_view text, std::int64_t& out) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && end == text.data() + text.size() && !text.empty();
}

bool parse_real(std::string_view text, double& out) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && end == text.data() + text.size() && !text.empty();
}

// ---- PLY (paulbourke.net/dataformats/ply) -------------------------------------------------------------------

enum class Type { kNone, kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

Type parse_type(std::string_view t) {
  if (t == "char" || t == "int8") return Type::kInt8;
  if (t == "uchar" || t == "uint8") return Type::kUint8;
  if (t == "short" || t == "int16") return Type::kInt16;
  if (t == "ushort" || t == "uint16") return Type::kUint16;
  if (t == "int" || t == "int32") return Type::kInt32;
  if (t == "uint" || t == "uint32") return Type::kUint32;
  if (t == "float" || t == "float32") return Type::kFloat32;
  if (t == "double" || t == "float64") return Type::kFloat64;
  return Type::kNone;
}

std::size_t type_size(Type t) {
  switch (t) {
    case Type::kInt8: case Type::kUint8: return 1;
    case Type::kInt16: case Type::kUint16: return 2;
    case Type::kInt32: case Type::kUint32: case Type::kFloat32: return 4;
    case Type::kFloat64: return 8;
    case Type::kNone: break;
  }
  return 0;
}

bool is_integer(Type t) { return t != Type::kFloat32 && t != Type::kFloat64 && t != Type::kNone; }

struct Property {
  std::string name;
  Type type = Type::kNone;
  Type count_type = Type::kNone;  // a list when set
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

enum class Format { kAscii, kLittle, kBig };

struct Header {
  Format format = Format::kAscii;
  std::vector<Element> elements;
  std::size_t body = 0;  // offset of the first byte after end_header's line
};

void add_property(Header& h, const std::vector<std::string_view>& w, std::size_t line) {
  const std::string where = "header line " + std::to_string(line) + ": ";
  if (h.elements.empty()) fail(where + "a property before any element");
  Property p;
  const bool list = w.size() >= 2 && w[1] == "list";
  if (w.size() != (list ? 5u : 3u))
    fail(where + "use 'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME'");
  p.name = std::string(w.back());
  p.type = parse_type(w[list ? 3 : 1]);
  if (list) p.count_type = parse_type(w[2]);
  if (p.type == Type::kNone || (list && p.count_type == Type::kNone)) {
    const std::string_view bad = list && p.count_type == Type::kNone ? w[2] : w[list ? 3 : 1];
    fail(where + "unknown type '" + std::string(bad.substr(0, 40)) +
         "' (use char, uchar, short, ushort, int, uint, float or double)");
  }
  if (list && !is_integer(p.count_type)) fail(where + "a list's count must have an integer type");
  h.elements.back().properties.push_back(std::move(p));
}

void add_element(Header& h, const std::vector<std::string_view>& w, std::size_t line) {
  const std::string where = "header line " + std::to_string(line) + ": ";
  std::int64_t count = -1;
  if (w.size() != 3 || !parse_int(w[2], count) || count < 0)
    fail(where + "use 'element NAME COUNT' with a count of 0 or more");
  if (count > std::numeric_limits<std::int32_t>::max()) fail(where + "element '" + std::string(w[1]) + "' is too large");
  h.elements.push_back({std::string(w[1]), static_cast<std::uint64_t>(count), {}});
}

Header parse_header(std::string_view bytes) {
  Header h;
  Lines lines(bytes);
  std::string_view line;
  bool format = false, ended = false;
  while (!ended && lines.next(line)) {
    const std::vector<std::string_view> w = words(line);
    const std::size_t n = lines.number();
    const bool cut = lines.position() == bytes.size() && bytes.back() != '\n';  // a last line without its newline
    if (cut && !(w.size() == 1 && w[0] == "end_header")) break;
    if (n == 1) {
      if (w.size() != 1 || w[0] != "ply") fail("it does not begin with the line 'ply'");
      continue;
    }
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "format") {
      if (w.size() != 3 || (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian"))
        fail("header line " + std::to_string(n) + ": use 'format ascii|binary_little_endian|binary_big_endian 1.0'");
      h.format = w[1] == "ascii" ? Format::kAscii : w[1] == "binary_little_endian" ? Format::kLittle : Format::kBig;
      format = true;
    } else if (w[0] == "element") {
      add_element(h, w, n);
    } else if (w[0] == "property") {
      add_property(h, w, n);
    } else if (w[0] == "end_header") {
      ended = true;
    } else {
      fail("header line " + std::to_string(n) + ": unknown keyword '" + std::string(w[0]).substr(0, 40) + "'");
    }
  }
  if (!ended) fail("its header ends before 'end_header' (is the file cut short?)");
  if (!format) fail("its header has no 'format' line");
  h.body = lines.position();
  return h;
}

// The instances' values, one after the other, as the header types them.
class ValueReader {
 public:
  virtual ~ValueReader() = default;
  virtual void begin(const std::string& what) = 0;  // the next instance ("vertex 3")
  virtual double value(Type t) = 0;
  virtual void end() = 0;
};

class AsciiReader : public ValueReader {
 public:
  AsciiReader(std::string_view bytes, std::size_t body) : lines_(bytes, body) {}
  void begin(const std::string& what) override {
    what_ = what;
    std::string_view line;
    do {
      if (!lines_.next(line)) fail("the file ends before " + what + " (is it cut short?)");
      words_ = words(line);
    } while (words_.empty());
    next_ = 0;
  }
  double value(Type t) override {
    if (next_ >= words_.size()) fail(what_ + " has fewer values than its properties (one line per instance)");
    const std::string_view text = words_[next_++];
    std::int64_t i = 0;
    double x = 0;
    if (is_integer(t) ? !parse_int(text, i) : !parse_real(text, x))
      fail(what_ + ": '" + std::string(text.substr(0, 40)) + "' is not " + (is_integer(t) ? "an integer" : "a number"));
    return is_integer(t) ? static_cast<double>(i) : x;
  }
  void end() override {
    if (next_ != words_.size()) fail(what_ + " has more values than its properties (one line per instance)");
  }

 private:
  Lines lines_;
  std::vector<std::string_view> words_;
  std::size_t next_ = 0;
  std::string what_;
};

class BinaryReader : public ValueReader {
 public:
  BinaryReader(std::string_view bytes, std::size_t body, bool big) : bytes_(bytes), pos_(body), big_(big) {}
  void begin(const std::string& what) override { what_ = what; }
  double value(Type t) override {
    const std::size_t n = type_size(t);
    if (bytes_.size() - pos_ < n) fail("the file ends within " + what_ + " (is it cut short?)");
    unsigned char b[8];
    std::memcpy(b, bytes_.data() + pos_, n);
    pos_ += n;
    if (big_ != (std::endian::native == std::endian::big))
      for (std::size_t k = 0; k < n / 2; ++k) std::swap(b[k], b[n - 1 - k]);
    return decode(t, b);
  }
  void end() override {}

 private:
  static double decode(Type t, const unsigned char* b) {
    const auto as = [b]<typename T>(T) {
      T v;
      std::memcpy(&v, b, sizeof v);
      return static_cast<double>(v);
    };
    switch (t) {
      case Type::kInt8: return as(std::int8_t{});
      case Type::kUint8: return as(std::uint8_t{});
      case Type::kInt16: return as(std::int16_t{});
      case Type::kUint16: return as(std::uint16_t{});
      case Type::kInt32: return as(std::int32_t{});
      case Type::kUint32: return as(std::uint32_t{});
      case Type::kFloat32: return as(float{});
      case Type::kFloat64: return as(double{});
      case Type::kNone: break;
    }
    return 0;
  }
  std::string_view bytes_;
  std::size_t pos_;
  bool big_;
  std::string what_;
};

bool in_range(Type t, double v) {
  switch (t) {
    case Type::kInt8: return v >= -128 && v <= 127;
    case Type::kUint8: return v >= 0 && v <= 255;
    case Type::kInt16: return v >= -32768 && v <= 32767;
    case Type::kUint16: return v >= 0 && v <= 65535;
    case Type::kInt32: return v >= -2147483648.0 && v <= 2147483647.0;
    case Type::kUint32: return v >= 0 && v <= 4294967295.0;
    default: return true;
  }
}

const Element* find_element(const Header& h, const char* name) {
  for (const Element& e : h.elements)
    if (e.name == name) return &e;
  return nullptr;
}

bool is_corners(const Property& p) {
  return p.count_type != Type::kNone && (p.name == "vertex_indices" || p.name == "vertex_index");
}

// The vertex and face elements assimp builds the mesh from: present and typed as it needs them.
void check_elements(const Header& h) {
  const Element* vertex = find_element(h, "vertex");
  if (vertex == nullptr) fail("it has no 'vertex' element");
  for (const char* axis : {"x", "y", "z"}) {
    bool found = false;
    for (const Property& p : vertex->properties) found = found || (p.name == axis && p.count_type == Type::kNone);
    if (!found) fail("its 'vertex' element has no scalar property '" + std::string(axis) + "'");
  }
  const Element* face = find_element(h, "face");
  if (face == nullptr || face->count == 0) fail("it has no faces (no 'face' element, or 0 of them): it is no mesh");
  bool corners = false;
  for (const Property& p : face->properties) {
    if (is_corners(p) && !is_integer(p.type)) fail("its face " + p.name + " must have an integer type");
    corners = corners || is_corners(p);
  }
  if (!corners) fail("its 'face' element has no list property vertex_indices");
}

// Every instance of every element, in the file's order: complete, numbers of their types, finite coordinates,
// corners that name vertices the file has.
void check_body(const Header& h, ValueReader& r) {
  const std::uint64_t vertices = find_element(h, "vertex")->count;
  for (const Element& e : h.elements) {
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    for (std::uint64_t i = 0; i < e.count; ++i) {
      const std::string what = e.name.substr(0, 40) + " " + std::to_string(i);
      r.begin(what);
      for (const Property& p : e.properties) {
        const bool list = p.count_type != Type::kNone;
        const double n = list ? r.value(p.count_type) : 1;
        if (list && (n < 0 || !in_range(p.count_type, n))) fail(what + ": a list of " + std::to_string(n) + " values");
        const bool corners = is_face && is_corners(p);
        if (corners && n < 3) fail(what + " has " + std::to_string(static_cast<int>(n)) + " corners (3 or more make a face)");
        for (double k = 0; k < n; ++k) {
          const double v = r.value(p.type);
          if (!in_range(p.type, v)) fail(what + ": " + p.name + " is out of its type's range");
          if (is_vertex && !list && (p.name == "x" || p.name == "y" || p.name == "z") && !std::isfinite(v))
            fail(what + ": its " + p.name + " is not a finite number");
          if (corners && (v < 0 || v >= static_cast<double>(vertices)))
            fail(what + " names vertex " + std::to_string(static_cast<long long>(v)) + ", but the file has " +
                 std::to_string(vertices) + " vertices (numbered from 0)");
        }
      }
      r.end();
    }
  }
}

// ---- OBJ (Wavefront) ----------------------------------------------------------------------------------------

struct ObjCounts {
  std::uint64_t seen[3] = {0, 0, 0};  // v, vt, vn read so far
  std::uint64_t max[3] = {0, 0, 0};   // the largest positive index named, of each
  std::size_t max_line[3] = {0, 0, 0};
  std::uint64_t faces = 0;
};

// A corner "V", "V/T", "V//N" or "V/T/N" (1-based; negative counts back from the last one read).
void check_corner(std::string_view corner, ObjCounts& c, std::size_t line) {
  static const char* const kind[3] = {"vertex", "texture coordinate", "normal"};
  const std::string where = "line " + std::to_string(line) + ": '" + std::string(corner.substr(0, 40)) + "' ";
  std::vector<std::string_view> parts;
  for (std::size_t from = 0;;) {
    const std::size_t slash = std::min(corner.find('/', from), corner.size());
    parts.push_back(corner.substr(from, slash - from));
    if (slash == corner.size()) break;
    from = slash + 1;
  }
  if (parts.size() > 3) fail(where + "has more than three parts (use V, V/T, V//N or V/T/N)");
  for (std::size_t part = 0; part < parts.size(); ++part) {
    if (parts[part].empty() && part > 0) continue;  // V//N: no texture coordinate
    std::int64_t i = 0;
    if (!parse_int(parts[part], i) || i == 0) fail(where + "is no corner (use V, V/T, V//N or V/T/N, counted from 1)");
    if (i < 0 && static_cast<std::uint64_t>(-(i + 1)) >= c.seen[part])
      fail(where + "counts back past the first " + kind[part]);
    if (i > 0 && static_cast<std::uint64_t>(i) > c.max[part]) {
      c.max[part] = static_cast<std::uint64_t>(i);
      c.max_line[part] = line;
    }
  }
}

void check_obj_line(const std::vector<std::string_view>& w, ObjCounts& c, std::size_t line) {
  const std::string where = "line " + std::to_string(line) + ": ";
  if (w[0] == "v") {
    double x = 0;
    if (w.size() < 4) fail(where + "a vertex needs x, y and z");
    for (std::size_t k = 1; k < w.size(); ++k)
      if (!parse_real(w[k], x) || (k <= 3 && !std::isfinite(x)))
        fail(where + "'" + std::string(w[k].substr(0, 40)) + "' is not a finite number");
    ++c.seen[0];
  } else if (w[0] == "vt") {
    ++c.seen[1];
  } else if (w[0] == "vn") {
    ++c.seen[2];
  } else if (w[0] == "f" || w[0] == "l" || w[0] == "p") {
    const std::size_t need = w[0] == "f" ? 3 : 1;
    if (w.size() - 1 < need)
      fail(where + "'" + std::string(w[0]) + "' with " + std::to_string(w.size() - 1) + " corners (a face needs 3)");
    for (std::size_t k = 1; k < w.size(); ++k) check_corner(w[k], c, line);
    if (w[0] == "f") ++c.faces;
  }
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError("mesh " + path.string() + " cannot be opened");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

std::string ply_fault(std::string_view bytes) {
  try {
    const Header h = parse_header(bytes);
    check_elements(h);
    if (h.format == Format::kAscii) {
      AsciiReader r(bytes, h.body);
      check_body(h, r);
    } else {
      BinaryReader r(bytes, h.body, h.format == Format::kBig);
      check_body(h, r);
    }
  } catch (const Fault& f) {
    return f.what();
  }
  return {};
}

std::string obj_fault(std::string_view bytes) {
  try {
    ObjCounts c;
    Lines lines(bytes);
    std::string_view line;
    while (lines.next(line)) {
      if (line.find('\0') != std::string_view::npos) fail("line " + std::to_string(lines.number()) + " holds a NUL byte (not a text file)");
      const std::vector<std::string_view> w = words(line.substr(0, line.find('#')));
      if (!w.empty()) check_obj_line(w, c, lines.number());
    }
    static const char* const kind[3] = {"vertex", "texture coordinate", "normal"};
    for (int k = 0; k < 3; ++k)
      if (c.max[k] > c.seen[k])
        fail("line " + std::to_string(c.max_line[k]) + " names " + kind[k] + " " + std::to_string(c.max[k]) +
             ", but the file has " + std::to_string(c.seen[k]));
    if (c.faces == 0) fail("it has no faces ('f' lines): it is no mesh");
  } catch (const Fault& f) {
    return f.what();
  }
  return {};
}

void check_mesh_file(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  const std::string bytes = read_file(path);
  const std::string fault = ext == ".ply" ? ply_fault(bytes) : ext == ".obj" ? obj_fault(bytes) : "not .ply or .obj";
  if (!fault.empty()) throw ConfigError("mesh " + path.string() + " is refused: " + fault);
}

}  // namespace mmt::controlled
