#pragma once
// Runs the real executables as child processes for integration tests: output captured to a file, exit code
// returned, a hard timeout (SIGKILL) so a hung child cannot hang the suite.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace mmt::test {

struct ProcessResult {
  int exit_code = -1;  //!< the child's exit status; 128 + signal when killed
  std::string output;  //!< stdout and stderr, interleaved
  bool timed_out = false;
};

class Process {
 public:
  //! Starts `argv` (argv[0] is the executable path) with extra environment entries "NAME=value".
  explicit Process(std::vector<std::string> argv, std::vector<std::string> env = {});
  ~Process();
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  //! Waits up to `timeout_s`, then kills the child.
  ProcessResult wait(double timeout_s);
  //! Waits up to `timeout_s` until the child's output holds `text` (true); false when it exited or the time
  //! passed first. How tests sequence processes: on what a node says it has done, never on a guessed sleep.
  bool wait_for_output(const std::string& text, double timeout_s);
  //! Waits for the node's start line ("running on domain"): its participant is up and its loops started.
  bool wait_until_running(double timeout_s = 20.0) { return wait_for_output("running on domain", timeout_s); }
  //! The child's output so far.
  std::string output_so_far() const;
  //! Sends `sig` to the running child (e.g. SIGSTOP/SIGCONT to freeze a node); false when it is not running.
  bool signal(int sig);

 private:
  int pid_ = -1;
  std::string log_path_;
};

//! Starts and waits.
ProcessResult run_process(std::vector<std::string> argv, double timeout_s, std::vector<std::string> env = {});

//! The JSON document in `path`; a discarded (is_discarded()) value when missing or malformed.
nlohmann::json read_json(const std::string& path);

//! A fresh temporary directory for a test's files.
std::string make_temp_dir(const std::string& tag);

}  // namespace mmt::test
