#include "common/cli.hpp"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <cmath>
#include <sstream>

#include "common/error.hpp"

namespace mmt {
namespace {

template <typename T>
T parse_number(std::string_view name, std::string_view text) {
  T value{};
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || text.empty()) {
    if constexpr (std::is_integral_v<T>) {  // "2000.5": a number, but not the whole one the option counts
      const std::string copy(text);
      char* stop = nullptr;
      const double x = std::strtod(copy.c_str(), &stop);
      if (!copy.empty() && stop == copy.c_str() + copy.size() && std::isfinite(x))
        throw ConfigError("--" + std::string(name) + ": '" + copy + "' is not an integer (give a whole number)");
    }
    throw ConfigError("--" + std::string(name) + ": '" + std::string(text) + "' is not a number");
  }
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(value)) throw ConfigError("--" + std::string(name) + ": the value must be finite");
  }
  return value;
}

template <typename T>
std::string range_text(T min, T max) {
  std::ostringstream s;
  s << "[" << min << ", " << max << "]";
  return s.str();
}

// "(default V)" from the bound variable's value at registration (the config struct's default), unless the help
// already says what the default is.
template <typename T>
std::string with_default(std::string help, const T& value) {
  if (help.find("default") != std::string::npos) return help;
  std::ostringstream s;
  s << value;
  if (s.str().empty()) return help;
  return help + " (default " + s.str() + ")";
}

// Edit distance (optimal string alignment): insertions, deletions, substitutions and swaps of two neighbours
// ("cuont" is one swap from "count") each count one.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[a.size()][b.size()];
}

}  // namespace

CliParser::CliParser(std::string program, std::string description)
    : program_(std::move(program)), description_(std::move(description)) {}

void CliParser::flag(std::string name, bool* out, std::string help) {
  options_.push_back({std::move(name), "", std::move(help), [out](std::string_view) { *out = true; }});
}

void CliParser::option(std::string name, std::string metavar, std::string* out, std::string help) {
  custom(std::move(name), std::move(metavar), [out](std::string_view v) { *out = std::string(v); },
         with_default(std::move(help), *out));
}

void CliParser::option(std::string name, std::string metavar, double* out, std::string help, double min, double max) {
  const std::string n = name;
  custom(std::move(name), std::move(metavar), [n, out, min, max](std::string_view v) {
    const double x = parse_number<double>(n, v);
    if (x < min || x > max)
      throw ConfigError("--" + n + ": " + std::string(v) + " is out of range " + range_text(min, max));
    *out = x;
  }, with_default(std::move(help), *out) + " " + range_text(min, max));
}

void CliParser::option(std::string name, std::string metavar, int* out, std::string help, int min, int max) {
  const std::string n = name;
  custom(std::move(name), std::move(metavar), [n, out, min, max](std::string_view v) {
    const int x = parse_number<int>(n, v);
    if (x < min || x > max)
      throw ConfigError("--" + n + ": " + std::string(v) + " is out of range " + range_text(min, max));
    *out = x;
  }, with_default(std::move(help), *out) + " " + range_text(min, max));
}

void CliParser::choice(std::string name, std::string* out, std::vector<std::string> choices, std::string help) {
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : "|") + c;
  const std::string n = name;
  custom(std::move(name), list, [n, out, choices, list](std::string_view v) {
    for (const auto& c : choices) {
      if (c == v) {
        *out = c;
        return;
      }
    }
    throw ConfigError("--" + n + ": unknown value '" + std::string(v) + "'; use one of " + list);
  }, std::find(choices.begin(), choices.end(), *out) != choices.end() ? with_default(std::move(help), *out)
                                                                        : std::move(help));
}

void CliParser::custom(std::string name, std::string metavar, std::function<void(std::string_view)> set,
                       std::string help) {
  options_.push_back({std::move(name), std::move(metavar), std::move(help), std::move(set)});
}

const CliParser::Option* CliParser::find(std::string_view name) const {
  for (const auto& o : options_)
    if (o.name == name) return &o;
  return nullptr;
}

bool CliParser::parse(int argc, const char* const* argv) {
  for (int i = 1; i < argc; ++i) {
    std::string_view arg = argv[i];
    if (arg == "-h" || arg == "--help") return false;
    if (arg.substr(0, 2) != "--")
      throw ConfigError("unexpected argument '" + std::string(arg) + "'; see " + program_ + " --help");
    arg.remove_prefix(2);
    std::string_view value;
    bool has_value = false;
    if (const auto eq = arg.find('='); eq != std::string_view::npos) {
      value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      has_value = true;
    }
    for (const auto& [old_name, name] : aliases_) {
      if (arg != old_name) continue;
      std::fprintf(stderr, "%s: --%s is deprecated: use --%s (same meaning)\n", program_.c_str(), old_name.c_str(),
                   name.c_str());
      arg = name;
      break;
    }
    const Option* o = find(arg);
    if (o == nullptr) throw ConfigError("unknown option --" + std::string(arg) + nearest(arg) + "; see " + program_ +
                                        " --help");
    // A second value would silently replace the first: the user meant one of them, so ask which.
    if (given(o->name))
      throw ConfigError("--" + o->name + " is given twice; give it once (with the value you mean)");
    given_.emplace_back(o->name);
    if (o->metavar.empty()) {
      if (has_value) throw ConfigError("--" + std::string(arg) + " takes no value");
      o->set({});
      continue;
    }
    if (!has_value) {
      if (i + 1 >= argc) throw ConfigError("--" + std::string(arg) + " needs a value (" + o->metavar + ")");
      value = argv[++i];
    }
    o->set(value);
  }
  return true;
}

std::string CliParser::nearest(std::string_view typed) const {
  // Close enough to be a typo: a third of the name's length (at least one edit), e.g. --scenarioo, --duraton.
  const std::size_t limit = std::max<std::size_t>(1, typed.size() / 3);
  std::string best;
  std::size_t best_distance = limit + 1;
  for (const auto& o : options_) {
    const std::size_t d = edit_distance(typed, o.name);
    if (d < best_distance) best_distance = d, best = o.name;
  }
  return best.empty() ? "" : " (did you mean --" + best + "?)";
}

bool CliParser::given(std::string_view name) const {
  return std::find(given_.begin(), given_.end(), name) != given_.end();
}

void CliParser::only_with(std::string_view name, bool applies, std::string_view needs) const {
  if (applies || !given(name)) return;
  throw ConfigError("--" + std::string(name) + " applies only with " + std::string(needs) +
                    " (here it would have no effect); leave it out");
}

void CliParser::alias(std::string old_name, std::string name) {
  aliases_.emplace_back(std::move(old_name), std::move(name));
}

std::string CliParser::help() const {
  std::ostringstream s;
  s << "usage: " << program_ << " [options]\n" << description_ << "\n\noptions:\n";
  for (const auto& o : options_) {
    std::string left = "  --" + o.name + (o.metavar.empty() ? "" : " " + o.metavar);
    s << left;
    if (left.size() < 30) s << std::string(30 - left.size(), ' ');
    else s << "\n" << std::string(30, ' ');
    s << o.help << "\n";
  }
  s << "  -h, --help                  show this help\n"
    << "\neach option at most once (a repeated one is refused, not last-wins)\n"
    << "exit codes: 0 ok, 2 bad usage or configuration, 1 runtime failure\n";
  return s.str();
}

void add_common_options(CliParser& cli, CommonOptions& o) {
  cli.option("duration", "S", &o.duration_s, "run for S seconds; 0 runs until Ctrl-C", 0.0, 86400.0 * 365);
  cli.option("qos", "FILE", &o.qos_file,
             "Fast DDS XML profiles (default: $FASTRTPS_DEFAULT_PROFILES_FILE, else the repo's qos/mmt.xml)");
  cli.option("domain", "N", &o.domain, "DDS domain id (default: the participant profile's)", 0, 232);
  cli.option("summary-json", "FILE", &o.summary_json, "write a machine-readable summary to FILE at exit");
  cli.option("log", "DIR", &o.log_dir, "write CSV streams (per frame / per tick) into DIR");
  cli.custom("netem", "SPEC", [&o](std::string_view v) { o.netem = netem::parse_netem_spec(v); },
             "emulate the network on what this node receives, tc-netem syntax, e.g. \"delay 50ms 5ms loss 1%\" "
             "(UDP on 127.0.0.1 only while set, or on --interface)");
  cli.custom("interface", "ADDR", [&o](std::string_view v) {
    const std::vector<double> q = parse_number_list("--interface", v, 4, '.', "; use an IPv4 address, e.g. 10.0.0.2");
    for (const double x : q)
      if (x < 0 || x > 255 || x != std::floor(x)) throw ConfigError("--interface " + std::string(v) + ": not an IPv4 address");
    o.interface_address = std::string(v);
  }, "send and receive DDS only on this IPv4 address (two machines; with --netem the emulator binds it)");
  cli.custom("discovery-server", "ADDR:PORT", [&o](std::string_view v) {
    const auto colon = v.rfind(':');
    const std::string addr(v.substr(0, colon == std::string_view::npos ? 0 : colon));
    std::vector<double> q;
    try {
      if (colon != std::string_view::npos) q = parse_number_list("--discovery-server", addr, 4, '.');
    } catch (const ConfigError&) {
      q.clear();  // reported below, with the fix
    }
    int port = 0;
    const auto port_text = colon == std::string_view::npos ? std::string_view{} : v.substr(colon + 1);
    const auto [end, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
    const bool port_ok = ec == std::errc() && end == port_text.data() + port_text.size() && port > 0 && port < 65536;
    bool ok = q.size() == 4;
    for (const double x : q) ok = ok && x >= 0 && x <= 255 && x == std::floor(x);
    if (ok && !port_ok)  // a good address with a bad port: say which part is wrong
      throw ConfigError("--discovery-server '" + std::string(v) + "': the port '" + std::string(port_text) +
                        "' is not one of 1-65535; give the port the server listens on, e.g. " + addr + ":11811");
    if (!ok)
      throw ConfigError("--discovery-server '" + std::string(v) +
                        "': use ADDR:PORT with an IPv4 address, e.g. 203.0.113.7:11811 (where `fastdds discovery -i 0 "
                        "-l ADDR -p PORT` runs)");
    o.discovery_server = std::string(v);
  }, "discover peers through the Fast DDS Discovery Server (id 0) at ADDR:PORT, no multicast (qos/wan.xml)");
}

std::vector<std::string> host_ipv4_addresses() {
  std::vector<std::string> out;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return out;
  for (const ifaddrs* a = list; a != nullptr; a = a->ifa_next) {
    if (a->ifa_addr == nullptr || a->ifa_addr->sa_family != AF_INET) continue;
    sockaddr_in in{};
    std::memcpy(&in, a->ifa_addr, sizeof in);
    char text[INET_ADDRSTRLEN] = {};
    if (inet_ntop(AF_INET, &in.sin_addr, text, sizeof text) != nullptr &&
        std::find(out.begin(), out.end(), text) == out.end())
      out.emplace_back(text);
  }
  freeifaddrs(list);
  return out;
}

void check_interface_address(const CommonOptions& o) {
  if (o.interface_address.empty()) return;
  const std::vector<std::string> host = host_ipv4_addresses();
  if (o.interface_address != "0.0.0.0" && std::find(host.begin(), host.end(), o.interface_address) != host.end())
    return;
  std::string list;
  for (const std::string& a : host) list += (list.empty() ? "" : ", ") + a;
  throw ConfigError("--interface " + o.interface_address +
                    (o.interface_address == "0.0.0.0" ? ": 0.0.0.0 (any) names no one interface; leave --interface "
                                                        "out to use them all, or give one of this host's addresses: "
                                                      : ": not an address of this host; use one of: ") +
                    (list.empty() ? "(none found)" : list));
}

std::vector<std::string> split_list(std::string_view option, std::string_view text, char separator) {
  std::vector<std::string> items;
  for (std::size_t from = 0; from <= text.size();) {
    const std::size_t at = std::min(text.find(separator, from), text.size());
    items.emplace_back(text.substr(from, at - from));
    if (items.back().empty())
      throw ConfigError(std::string(option) + " '" + std::string(text) + "': an empty item; separate items by single '" +
                        std::string(1, separator) + "'");
    from = at + 1;
  }
  return items;
}

std::vector<double> parse_number_list(std::string_view option, std::string_view text, std::size_t count,
                                      char separator, std::string_view fix) {
  const std::string where = std::string(option) + " '" + std::string(text) + "': ";
  std::vector<double> out;
  std::size_t from = 0;
  for (;;) {
    const std::size_t at = std::min(text.find(separator, from), text.size());
    const std::string item(text.substr(from, at - from));
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(v))
      throw ConfigError(where + "'" + item + "' is not a number" + std::string(fix));
    out.push_back(v);
    if (at == text.size()) break;
    from = at + 1;
  }
  if (out.size() != count)
    throw ConfigError(where + "expected " + std::to_string(count) + " numbers" + std::string(fix));
  return out;
}

}  // namespace mmt
