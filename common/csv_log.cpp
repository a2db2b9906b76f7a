#include "common/csv_log.hpp"

#include <cerrno>
#include <cstdarg>
#include <cstring>
#include <filesystem>

#include "common/log.hpp"

namespace mmt {

CsvLog::CsvLog(const std::string& dir, const std::string& name, const std::string& header) {
  if (dir.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  path_ = dir + "/" + name + ".csv";
  file_ = std::fopen(path_.c_str(), "w");
  if (file_ == nullptr) {
    log::error("--log: cannot write '%s' (%s); the run continues without this log", path_.c_str(),
               std::strerror(errno));
    return;
  }
  std::fprintf(file_, "%s\n", header.c_str());
}

CsvLog::~CsvLog() {
  if (file_ != nullptr) std::fclose(file_);
}

void CsvLog::row(const char* fmt, ...) {
  if (file_ == nullptr) return;
  va_list args;
  va_start(args, fmt);
  std::vfprintf(file_, fmt, args);
  va_end(args);
  std::fputc('\n', file_);
}

}  // namespace mmt
