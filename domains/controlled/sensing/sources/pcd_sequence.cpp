#include "domains/controlled/sensing/sources/pcd_sequence.hpp"

#include <pcl/io/pcd_io.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "common/error.hpp"
#include "domains/controlled/sensing/sources/depth_image.hpp"

namespace mmt::controlled {

namespace fs = std::filesystem;

namespace {
// "PREFIX_000042.EXT": the one naming of numbered frame files.
std::string numbered_name(const char* prefix, std::uint64_t index, const char* ext) {
  char name[48];
  std::snprintf(name, sizeof name, "%s_%06llu.%s", prefix, static_cast<unsigned long long>(index), ext);
  return name;
}
}  // namespace

std::string pcd_frame_name(std::uint64_t index) { return numbered_name("frame", index, "pcd"); }
std::string png_frame_name(std::uint64_t index) { return numbered_name("depth", index, "png"); }

std::vector<Nanos> read_stamps_file(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError("cannot read " + path.string());
  std::vector<Nanos> stamps;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (number == 1 && line.rfind("frame", 0) == 0) continue;  // the header
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    long long frame = 0, ns = 0;
    char comma = 0;
    std::istringstream fields(line);
    if (!(fields >> frame >> comma >> ns) || comma != ',' || frame != static_cast<long long>(stamps.size()) || ns <= 0 ||
        (!stamps.empty() && ns < stamps.back()))
      throw ConfigError(path.string() + " line " + std::to_string(number) +
                        ": expected 'frame,capture_ns' with frames from 0 in order and stamps that never go back");
    stamps.push_back(ns);
  }
  return stamps;
}

std::vector<Pose> read_motion_file(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError("cannot read " + path.string());
  std::vector<Pose> poses;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream fields(line);
    std::array<double, 12> v{};
    for (double& x : v)
      if (!(fields >> x))
        throw ConfigError(path.string() + " line " + std::to_string(number) +
                          ": expected 12 numbers (a row-major 3x4 [R|t])");
    Eigen::Matrix3d r;
    r << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
    if (!(r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-4) || r.determinant() < 0)
      throw ConfigError(path.string() + " line " + std::to_string(number) + ": R is not a rotation");
    Pose p;
    p.orientation = Eigen::Quaterniond(r).normalized();
    p.position = Eigen::Vector3d(v[3], v[7], v[11]);
    poses.push_back(p);
  }
  return poses;
}

std::string motion_line(const Pose& pose) {
  const Eigen::Matrix3d r = pose.orientation.toRotationMatrix();
  char buf[512];
  std::snprintf(buf, sizeof buf, "%.9f %.9f %.9f %.9f %.9f %.9f %.9f %.9f %.9f %.9f %.9f %.9f", r(0, 0), r(0, 1),
                r(0, 2), pose.position.x(), r(1, 0), r(1, 1), r(1, 2), pose.position.y(), r(2, 0), r(2, 1), r(2, 2),
                pose.position.z());
  return buf;
}

Intrinsics read_intrinsics_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError("cannot read " + path.string());
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(path.string() + ": not JSON (" + e.what() + ")");
  }
  Intrinsics k;
  const auto number = [&](const char* field, double fallback) {
    if (!j.contains(field)) return fallback;
    if (!j[field].is_number() || !(j[field].get<double>() > 0))
      throw ConfigError(path.string() + ": '" + field + "' must be a positive number");
    return j[field].get<double>();
  };
  k.width = static_cast<int>(number("width", k.width));
  k.height = static_cast<int>(number("height", k.height));
  k.fx = number("fx", k.fx);
  k.fy = number("fy", k.fy);
  k.cx = number("cx", k.cx);
  k.cy = number("cy", k.cy);
  k.fps = number("fps", k.fps);
  return k;
}

void write_intrinsics_json(const fs::path& path, const Intrinsics& k) {
  const nlohmann::json j = {{"width", k.width}, {"height", k.height}, {"fx", k.fx}, {"fy", k.fy},
                            {"cx", k.cx},       {"cy", k.cy},         {"fps", k.fps},
                            {"depth_scale", kDepthScalePerMetre}};
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw RuntimeError("cannot write " + path.string());
}

namespace {
// The frame files of one naming pattern, in order; ConfigError when a number is missing.
std::vector<fs::path> numbered_files(const fs::path& dir, const std::regex& pattern, const std::string& where,
                                     std::string (*name_of)(std::uint64_t)) {
  std::vector<std::pair<std::uint64_t, fs::path>> found;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    if (std::regex_match(name, m, pattern)) found.emplace_back(std::stoull(m[1].str()), e.path());
  }
  std::sort(found.begin(), found.end());
  std::vector<fs::path> files;
  for (std::size_t i = 0; i < found.size(); ++i) {
    if (found[i].first != found[0].first + i)
      throw ConfigError(where + ": frame " + name_of(found[0].first + i) + " is missing");
    files.push_back(found[i].second);
  }
  return files;
}
}  // namespace

PcdSource::PcdSource(const PcdSourceConfig& config) : config_(config) {
  const std::string where = config.option + config.dir.string();
  std::error_code ec;
  if (fs::exists(config.dir, ec) && !fs::is_directory(config.dir, ec))  // pcd:FILE: the folder was meant
    throw ConfigError(where + ": is a file, not a folder; pcd: replays a folder of frames (depth_NNNNNN.png or "
                      "frame_NNNNNN.pcd, as --record DIR writes them): give pcd:" +
                      (config.dir.has_parent_path() ? config.dir.parent_path().string() : std::string(".")));
  if (!fs::is_directory(config.dir, ec)) throw ConfigError(where + ": no such directory");
  files_ = numbered_files(config.dir, std::regex(R"(depth_(\d{6})\.png)"), where, png_frame_name);
  png_ = !files_.empty();
  if (!png_) files_ = numbered_files(config.dir, std::regex(R"(frame_(\d{6})\.pcd)"), where, pcd_frame_name);
  if (files_.empty()) throw ConfigError(where + ": no depth_NNNNNN.png or frame_NNNNNN.pcd files");
  // PCL's reader trusts a header: check first. A PNG is checked when read (libpng validates as it decodes).
  if (!png_)
    for (const auto& f : files_) headers_.push_back(check_pcd_file(f));
  if (fs::exists(config.dir / "intrinsics.json")) {
    intrinsics_ = read_intrinsics_json(config.dir / "intrinsics.json");
    std::ifstream in(config.dir / "intrinsics.json");
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.contains("depth_scale")) {
      if (!j["depth_scale"].is_number() || !(j["depth_scale"].get<double>() > 0))
        throw ConfigError((config.dir / "intrinsics.json").string() + ": 'depth_scale' must be a positive number");
      depth_scale_ = j["depth_scale"].get<double>();
    }
  }
  const auto count_must_match = [&](std::size_t n, const char* file) {
    if (n != files_.size())
      throw ConfigError(where + ": " + file + " has " + std::to_string(n) + " entries for " +
                        std::to_string(files_.size()) + " frames; they must match one to one");
  };
  if (fs::exists(config.dir / "ground_truth.motion")) {
    truth_ = read_motion_file(config.dir / "ground_truth.motion");
    count_must_match(truth_.size(), "ground_truth.motion");
  }
  if (fs::exists(config.dir / "frames.csv")) {
    stamps_ = read_stamps_file(config.dir / "frames.csv");
    count_must_match(stamps_.size(), "frames.csv");
  }
}

std::optional<Frame> PcdSource::next() {
  if (index_ >= files_.size()) return std::nullopt;
  Frame f;
  f.seq = index_;
  f.cloud = std::make_shared<Cloud>();
  if (png_) {
    const DepthImage depth = read_depth_png(files_[index_]);
    if (depth.width != intrinsics_.width || depth.height != intrinsics_.height)
      throw ConfigError(files_[index_].string() + ": " + std::to_string(depth.width) + " x " +
                        std::to_string(depth.height) + " pixels, but intrinsics.json says " +
                        std::to_string(intrinsics_.width) + " x " + std::to_string(intrinsics_.height));
    cloud_from_depth(depth, intrinsics_, depth_scale_, *f.cloud);
  } else {
    // pcl::io reads every PCD encoding (ascii, binary, binary_compressed) and any extra fields (rgba, label).
    read_pcd_cloud(files_[index_], headers_[index_], *f.cloud);
  }
  if (!truth_.empty()) f.truth_in_sensor = truth_[index_];
  if (!stamps_.empty()) {
    if (index_ == 0) first_delivered_ns_ = wall_now_ns();
    f.capture_ns = first_delivered_ns_ + (stamps_[index_] - stamps_[0]);
  }
  ++index_;
  return f;
}

Recorder::Recorder(const fs::path& dir, const Intrinsics& intrinsics) : dir_(dir) {
  std::error_code ec;
  created_dir_ = !fs::exists(dir, ec);
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw ConfigError("--record " + dir.string() + ": cannot create the directory");
  if (fs::exists(dir / pcd_frame_name(0)) || fs::exists(dir / png_frame_name(0)) ||
      fs::exists(dir / "ground_truth.motion"))
    throw ConfigError("--record " + dir.string() + ": already holds a recording; choose an empty directory");
  write_intrinsics_json(dir / "intrinsics.json", intrinsics);
  writer_ = std::thread([this] { run(); });
}

Recorder::~Recorder() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  writer_.join();
  // A run that recorded nothing (it failed before its first frame) leaves no half recording behind.
  if (written_ == 0) {
    std::error_code ec;
    fs::remove(dir_ / "intrinsics.json", ec);
    if (created_dir_ && fs::is_empty(dir_, ec)) fs::remove(dir_, ec);
  }
}

void Recorder::write(const Frame& frame) {
  std::unique_lock lock(mutex_);
  cv_.wait(lock, [&] { return queue_.size() < kMaxQueued || error_; });
  if (error_) std::rethrow_exception(error_);
  queue_.push_back(frame);  // shares the cloud: the pipeline never modifies a frame's cloud
  cv_.notify_all();
}

void Recorder::flush() {
  std::unique_lock lock(mutex_);
  cv_.wait(lock, [&] { return (queue_.empty() && !busy_) || error_; });
  if (error_) std::rethrow_exception(error_);
}

std::uint64_t Recorder::frames_written() const {
  std::lock_guard lock(mutex_);
  return written_;
}

void Recorder::run() {
  std::unique_lock lock(mutex_);
  while (true) {
    cv_.wait(lock, [&] { return !queue_.empty() || stop_; });
    if (queue_.empty() || error_) {
      if (stop_) return;
      queue_.clear();
      continue;
    }
    const Frame frame = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    lock.unlock();
    cv_.notify_all();
    try {
      write_now(frame);
    } catch (...) {
      lock.lock();
      error_ = std::current_exception();
      busy_ = false;
      cv_.notify_all();
      continue;
    }
    lock.lock();
    ++written_;
    busy_ = false;
    cv_.notify_all();
  }
}

void Recorder::write_now(const Frame& frame) {
  if (written_ == 0 && frame.truth_in_sensor) {
    motion_.open(dir_ / "ground_truth.motion");
    with_truth_ = true;
  }
  if (with_truth_ != frame.truth_in_sensor.has_value())
    throw RuntimeError("recording " + dir_.string() + ": the source's truth came and went; the motion file would misalign");
  if (written_ == 0) png_ = frame.cloud->isOrganized();
  if (png_ != frame.cloud->isOrganized())
    throw RuntimeError("recording " + dir_.string() + ": the source's frames changed from organised to not; a "
                       "replay reads one format");
  if (png_) {  // as the sensor gives it: a 16-bit depth image
    write_depth_png(dir_ / png_frame_name(written_), depth_from_cloud(*frame.cloud));
  } else {
    const fs::path file = dir_ / pcd_frame_name(written_);
    if (pcl::io::savePCDFileBinary(file.string(), *frame.cloud) != 0) throw RuntimeError("cannot write " + file.string());
  }
  // The stamps are all-or-nothing as the truth is: a source that stamps its first frame stamps them all.
  if (written_ == 0 && frame.capture_ns > 0) {
    stamps_.open(dir_ / "frames.csv");
    stamps_ << "frame,capture_ns\n";
  }
  if (stamps_.is_open()) {
    stamps_ << written_ << "," << frame.capture_ns << "\n";
    stamps_.flush();
    if (!stamps_) throw RuntimeError("cannot write " + (dir_ / "frames.csv").string());
  }
  if (with_truth_) {
    motion_ << motion_line(*frame.truth_in_sensor) << "\n";
    motion_.flush();
    if (!motion_) throw RuntimeError("cannot write " + (dir_ / "ground_truth.motion").string());
  }
}

}  // namespace mmt::controlled
