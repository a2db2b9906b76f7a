// libFuzzer: the command-line parser with the common options and one option of every kind. The input is argv,
// one argument per line; any input either parses or throws ConfigError.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/cli.hpp"
#include "common/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> args{"mmt-fuzz"};
  std::string cur;
  for (std::size_t i = 0; i < size; ++i) {
    const char c = static_cast<char>(data[i]);
    if (c == '\n') {
      args.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) args.push_back(cur);
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  argv.push_back(nullptr);

  mmt::CliParser cli("mmt-fuzz", "fuzz target");
  mmt::CommonOptions common;
  bool flag = false;
  std::string text, choice = "a";
  double d = 0.0;
  int n = 0;
  mmt::add_common_options(cli, common);
  cli.flag("--flag", &flag, "a flag");
  cli.option("--text", "S", &text, "a string");
  cli.option("--real", "X", &d, "a double", -1.0, 1.0);
  cli.option("--count", "N", &n, "an int", 1, 100000);
  cli.choice("--pick", &choice, {"a", "b"}, "a choice");
  try {
    if (!cli.parse(static_cast<int>(args.size()), argv.data())) (void)cli.help();
  } catch (const mmt::ConfigError&) {
  }
  return 0;
}
