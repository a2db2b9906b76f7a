#include "common/netem/netem_spec.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <sstream>
#include <vector>

#include "common/error.hpp"

namespace mmt::netem {
namespace {

const char* kForm =
    "expected tc-netem syntax: delay TIME [JITTER [CORR%]] [distribution normal|pareto], loss P% [CORR%], "
    "duplicate P%, reorder P%, rate RATE, seed N, outage AT DURATION (e.g. \"delay 50ms 5ms loss 1%\", "
    "\"delay 40ms outage 8s 2s\")";

class Tokens {
 public:
  explicit Tokens(std::string_view text) : text_(text) {
    std::size_t i = 0;
    while (i < text.size()) {
      while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
      const std::size_t start = i;
      while (i < text.size() && !std::isspace(static_cast<unsigned char>(text[i]))) ++i;
      if (i > start) tokens_.push_back(text.substr(start, i - start));
    }
  }
  bool done() const { return next_ >= tokens_.size(); }
  std::string_view peek() const { return done() ? std::string_view() : tokens_[next_]; }
  std::string_view take(const char* what) {
    if (done()) fail("'" + std::string(tokens_.empty() ? "" : tokens_.back()) + "' needs " + what);
    return tokens_[next_++];
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw ConfigError("--netem '" + std::string(text_) + "': " + why + "; " + kForm);
  }
  [[noreturn]] void bad(std::string_view token, const std::string& why) const {
    fail("bad token '" + std::string(token) + "' (" + why + ")");
  }

 private:
  std::string_view text_;
  std::vector<std::string_view> tokens_;
  std::size_t next_ = 0;
};

// A number followed by a suffix; returns false when the number part is malformed or the suffix is unknown.
bool split_number(std::string_view token, double& value, std::string_view& suffix) {
  const char* end = token.data() + token.size();
  auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (ec != std::errc() || !std::isfinite(value) || value < 0.0) return false;
  suffix = token.substr(static_cast<std::size_t>(ptr - token.data()));
  return true;
}

bool is_number(std::string_view token) {
  double v = 0;
  std::string_view suffix;
  return !token.empty() && (std::isdigit(static_cast<unsigned char>(token[0])) || token[0] == '.') &&
         split_number(token, v, suffix);
}

Nanos parse_time(const Tokens& t, std::string_view token) {
  double v = 0;
  std::string_view unit;
  if (!split_number(token, v, unit)) t.bad(token, "not a non-negative time");
  double scale = 0;
  if (unit == "s" || unit == "sec" || unit == "secs") scale = 1e9;
  else if (unit == "ms" || unit == "msec" || unit == "msecs") scale = 1e6;
  else if (unit == "us" || unit == "usec" || unit == "usecs") scale = 1e3;
  else t.bad(token, "a time needs a unit: s, ms or us");
  if (v * scale > 3600e9) t.bad(token, "more than an hour");
  return static_cast<Nanos>(std::llround(v * scale));
}

double parse_percent(const Tokens& t, std::string_view token, double max) {
  double v = 0;
  std::string_view unit;
  if (!split_number(token, v, unit) || (unit != "%" && !unit.empty())) t.bad(token, "not a percentage like 5%");
  if (v > max) t.bad(token, "above " + std::to_string(static_cast<int>(max)) + "%");
  return v / 100.0;
}

double parse_rate(const Tokens& t, std::string_view token) {
  double v = 0;
  std::string_view unit;
  if (!split_number(token, v, unit) || v <= 0.0) t.bad(token, "not a positive rate");
  double scale = 0;  // to bit/s; tc's bps units are bytes per second
  if (unit == "bit") scale = 1;
  else if (unit == "kbit") scale = 1e3;
  else if (unit == "mbit") scale = 1e6;
  else if (unit == "gbit") scale = 1e9;
  else if (unit == "bps") scale = 8;
  else if (unit == "kbps") scale = 8e3;
  else if (unit == "mbps") scale = 8e6;
  else if (unit == "gbps") scale = 8e9;
  else t.bad(token, "a rate needs a unit: bit, kbit, mbit, gbit, bps, kbps, mbps or gbps");
  return v * scale;
}

std::string format_time(Nanos ns) {
  std::ostringstream s;
  if (ns % 1'000'000 == 0) s << ns / 1'000'000 << "ms";
  else s << static_cast<double>(ns) / 1e3 << "us";
  return s.str();
}

std::string format_percent(double p) {
  std::ostringstream s;
  s << p * 100.0 << "%";
  return s.str();
}

}  // namespace

NetemSpec parse_netem_spec(std::string_view text) {
  Tokens t(text);
  if (t.done()) t.fail("the spec is empty");
  NetemSpec s;
  std::vector<std::string_view> seen;
  while (!t.done()) {
    const std::string_view key = t.take("a keyword");
    for (auto k : seen)
      if (k == key) t.bad(key, "given twice");
    seen.push_back(key);
    if (key == "delay") {
      s.delay_ns = parse_time(t, t.take("a time"));
      if (is_number(t.peek())) {
        s.jitter_ns = parse_time(t, t.take("a time"));
        if (is_number(t.peek())) s.delay_correlation = parse_percent(t, t.take("a percentage"), 99.0);
      }
      if (t.peek() == "distribution") {
        t.take("distribution");
        const std::string_view d = t.take("normal or pareto");
        if (d == "normal") s.distribution = Distribution::kNormal;
        else if (d == "pareto") s.distribution = Distribution::kPareto;
        else t.bad(d, "distribution must be normal or pareto");
        if (s.jitter_ns == 0) t.bad(d, "a distribution needs a jitter");
      }
    } else if (key == "loss") {
      if (t.peek() == "random") t.take("random");
      s.loss = parse_percent(t, t.take("a percentage"), 100.0);
      if (is_number(t.peek())) s.loss_correlation = parse_percent(t, t.take("a percentage"), 99.0);
    } else if (key == "duplicate") {
      s.duplicate = parse_percent(t, t.take("a percentage"), 100.0);
    } else if (key == "reorder") {
      s.reorder = parse_percent(t, t.take("a percentage"), 100.0);
    } else if (key == "rate") {
      s.rate_bps = parse_rate(t, t.take("a rate"));
    } else if (key == "outage") {
      s.outage_at_ns = parse_time(t, t.take("a start time (e.g. 8s)"));
      s.outage_ns = parse_time(t, t.take("a duration (e.g. 2s)"));
      if (s.outage_ns == 0) t.bad("outage", "its duration must be above 0");
    } else if (key == "seed") {
      const std::string_view v = t.take("a number");
      std::uint64_t seed = 0;
      auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), seed);
      if (ec != std::errc() || ptr != v.data() + v.size()) t.bad(v, "seed must be a non-negative integer");
      s.seed = seed;
    } else {
      t.bad(key, "unknown keyword");
    }
  }
  if (s.reorder > 0.0 && s.delay_ns == 0) t.fail("reorder needs a delay to overtake (as in tc netem)");
  return s;
}

std::string NetemSpec::describe() const {
  std::ostringstream s;
  const char* sep = "";
  auto part = [&](const std::string& text) {
    s << sep << text;
    sep = " ";
  };
  if (delay_ns > 0 || jitter_ns > 0) {
    std::string d = "delay " + format_time(delay_ns);
    if (jitter_ns > 0) d += " " + format_time(jitter_ns);
    if (delay_correlation > 0) d += " " + format_percent(delay_correlation);
    if (distribution == Distribution::kNormal) d += " distribution normal";
    if (distribution == Distribution::kPareto) d += " distribution pareto";
    part(d);
  }
  if (loss > 0) part("loss " + format_percent(loss) + (loss_correlation > 0 ? " " + format_percent(loss_correlation) : ""));
  if (duplicate > 0) part("duplicate " + format_percent(duplicate));
  if (reorder > 0) part("reorder " + format_percent(reorder));
  if (rate_bps > 0) {
    std::ostringstream r;
    r << rate_bps << "bit";
    part("rate " + r.str());
  }
  part("seed " + std::to_string(seed));
  if (outage_ns > 0) part("outage " + format_time(outage_at_ns) + " " + format_time(outage_ns));
  return s.str();
}

}  // namespace mmt::netem
