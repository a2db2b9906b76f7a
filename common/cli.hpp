#pragma once
// Command-line parsing into plain config structs. Each option writes into a caller-owned field and validates
// its value once, here at the boundary; a bad value throws ConfigError naming the option and the fix. The
// parser never exits: main() turns errors into exit code 2 and --help into the help text.
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/netem/netem_spec.hpp"

namespace mmt {

//! `text` as exactly `count` finite numbers separated by `separator` (e.g. "X,Y,Z"); ConfigError naming the
//! option, the text and `fix` otherwise. The one parser for every list-valued option.
std::vector<double> parse_number_list(std::string_view option, std::string_view text, std::size_t count,
                                      char separator = ',', std::string_view fix = "");
//! `text` split at `separator` into non-empty items; ConfigError naming the option when an item is empty.
std::vector<std::string> split_list(std::string_view option, std::string_view text, char separator = ',');

class CliParser {
 public:
  CliParser(std::string program, std::string description);

  void flag(std::string name, bool* out, std::string help);
  void option(std::string name, std::string metavar, std::string* out, std::string help);
  void option(std::string name, std::string metavar, double* out, std::string help, double min, double max);
  void option(std::string name, std::string metavar, int* out, std::string help, int min, int max);
  //! A string option restricted to `choices`.
  void choice(std::string name, std::string* out, std::vector<std::string> choices, std::string help);
  //! Custom option: `set` parses the value and throws ConfigError when it is bad.
  void custom(std::string name, std::string metavar, std::function<void(std::string_view)> set, std::string help);

  //! Parses argv. Returns false when -h/--help was given (print help()); throws ConfigError on bad usage: an
  //! unknown option (naming the nearest valid one), a missing or bad value, an option given twice.
  bool parse(int argc, const char* const* argv);
  std::string help() const;

  //! Whether --`name` was on the command line (after parse).
  bool given(std::string_view name) const;
  //! An option that would have no effect: when --`name` was given and `applies` is false, ConfigError
  //! "--NAME applies only with NEEDS (here it would have no effect); leave it out". The one wording for all.
  void only_with(std::string_view name, bool applies, std::string_view needs) const;
  //! `old_name` as a deprecated spelling of --`name`: it still works, with a note on stderr naming the new one.
  void alias(std::string old_name, std::string name);

 private:
  struct Option {
    std::string name;
    std::string metavar;  // empty for flags
    std::string help;
    std::function<void(std::string_view)> set;
  };
  const Option* find(std::string_view name) const;
  //! " (did you mean --NAME?)" for the option nearest to `typed` by edit distance, or "" when none is close.
  std::string nearest(std::string_view typed) const;

  std::string program_;
  std::string description_;
  std::vector<Option> options_;
  std::vector<std::pair<std::string, std::string>> aliases_;  // deprecated spelling -> the option's name
  std::vector<std::string> given_;
};

//! Options every mmt executable takes.
struct CommonOptions {
  double duration_s = 0.0;      //!< run time, s; 0 = until SIGINT/SIGTERM (or the end of the input)
  std::string qos_file;         //!< empty = FASTRTPS_DEFAULT_PROFILES_FILE, else the repo's qos/mmt.xml
  int domain = -1;              //!< DDS domain id; -1 = the participant profile's
  std::string summary_json;     //!< write the machine-readable summary here at exit (empty = don't)
  std::string log_dir;          //!< write CSV streams here (empty = don't)
  std::optional<netem::NetemSpec> netem;  //!< emulate this link on everything the participant receives
  std::string interface_address;  //!< --interface ADDR: DDS (and the emulator) on this IPv4 address only
  std::string discovery_server;   //!< --discovery-server ADDR:PORT: a Fast DDS Discovery Server (id 0) instead
};

void add_common_options(CliParser& cli, CommonOptions& options);

//! The IPv4 addresses of this host's interfaces (getifaddrs), loopback included, e.g. {"127.0.0.1", "10.0.0.2"}.
std::vector<std::string> host_ipv4_addresses();
//! `--interface ADDR` (when given) names an address of this host: ConfigError naming it and listing the host's
//! addresses otherwise (0.0.0.0, "any", is refused too: leaving --interface out means every interface).
void check_interface_address(const CommonOptions& options);

}  // namespace mmt
