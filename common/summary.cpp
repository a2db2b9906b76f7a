#include "common/summary.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <filesystem>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "common/error.hpp"

namespace mmt {

nlohmann::json stats_json(const Histogram& h, double scale) {
  return {{"mean", h.mean() * scale},
          {"p50", static_cast<double>(h.quantile(0.50)) * scale},
          {"p99", static_cast<double>(h.quantile(0.99)) * scale},
          {"max", static_cast<double>(h.max()) * scale},
          {"count", h.count()}};
}

void write_json_file(const std::string& path, const nlohmann::json& j) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw RuntimeError("cannot write summary '" + path + "': " + std::strerror(errno));
    out << j.dump(2) << "\n";
    if (!out) throw RuntimeError("cannot write summary '" + path + "': write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw RuntimeError("cannot write summary '" + path + "': " + std::strerror(errno));
}

namespace {
// Whether a file can be created in `dir`: a real probe (permission bits say little to root or on /proc).
bool can_create_in(const std::filesystem::path& dir) {
  const std::filesystem::path probe = dir / (".mmt-write-probe-" + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_CREAT | O_EXCL | O_WRONLY, 0600);
  if (fd < 0) return false;
  ::close(fd);
  ::unlink(probe.c_str());
  return true;
}
}  // namespace

void check_writable_file(const std::string& option, const std::string& path) {
  if (path.empty()) return;
  const std::filesystem::path p(path);
  const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw ConfigError(option + " '" + path + "': the folder '" + dir.string() + "' does not exist; create it first");
  if (std::filesystem::is_directory(p, ec)) throw ConfigError(option + " '" + path + "': is a folder; name a file");
  // The file is written next to itself and renamed (write_json_file), so the folder must take new files.
  if (!can_create_in(dir))
    throw ConfigError(option + " '" + path + "': cannot write into '" + dir.string() + "'; choose another path");
}

void check_writable_dir(const std::string& option, const std::string& path) {
  if (path.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec || !std::filesystem::is_directory(path) || !can_create_in(path))
    throw ConfigError(option + " '" + path + "': cannot create or write this folder; choose another path");
}

}  // namespace mmt
