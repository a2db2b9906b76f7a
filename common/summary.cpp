#include "common/summary.hpp"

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

}  // namespace mmt
