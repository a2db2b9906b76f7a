#pragma once
// CSV streams for --log DIR: one file per stream, a header line, then rows. Not for real-time threads (it does
// buffered stdio). A directory or file that cannot be written is reported once and the run goes on without that
// stream: logging must never stop an experiment.
#include <cstdio>
#include <string>

namespace mmt {

class CsvLog {
 public:
  //! Opens DIR/NAME.csv (creating DIR) and writes `header`; disabled (and says why on stderr) when that fails or
  //! when `dir` is empty.
  CsvLog(const std::string& dir, const std::string& name, const std::string& header);
  ~CsvLog();
  CsvLog(const CsvLog&) = delete;
  CsvLog& operator=(const CsvLog&) = delete;

  bool enabled() const { return file_ != nullptr; }
  [[gnu::format(printf, 2, 3)]] void row(const char* fmt, ...);
  const std::string& path() const { return path_; }

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
};

}  // namespace mmt
