#include "common/dds/dds_log.hpp"

#include <fastdds/dds/log/Log.hpp>

#include <atomic>
#include <deque>
#include <map>
#include <string>
#include <mutex>

#include "common/log.hpp"

namespace mmt::dds {
namespace {

namespace flog = eprosima::fastdds::dds;

std::atomic<int> quiet{0};

std::mutex& recent_mutex() {
  static std::mutex m;
  return m;
}
std::deque<std::string>& recent() {
  static std::deque<std::string> r;
  return r;
}

// Fast DDS repeats some warnings many times a second: each distinct message is printed the 1st, 10th, 100th, ... time, with its count.
bool worth_printing(const std::string& line, std::uint64_t& count) {
  static std::map<std::string, std::uint64_t> seen;
  if (seen.size() > 256) seen.clear();
  count = ++seen[line];
  std::uint64_t p = 1;
  while (p < count) p *= 10;
  return p == count;
}

// "Attempting to add existing reader, updating information." is a remote writer's answer to our own
// re-announcement (Participant::Reannouncer sends a fresh DATA(r) of every reader a few times after each
// discovery, to repair lost endpoint discovery early): the writer already has the reader and updates it, as
// meant. Nothing a user can act on, and it came in nearly every run: not shown.
bool is_reannouncement_echo(const flog::Log::Entry& e) {
  return e.kind == flog::Log::Kind::Warning && e.message.rfind("Attempting to add existing reader", 0) == 0;
}

class Consumer final : public flog::LogConsumer {
 public:
  void Consume(const flog::Log::Entry& e) override {
    if (is_reannouncement_echo(e)) return;
    const char* category = e.context.category != nullptr ? e.context.category : "?";
    const std::string line = std::string(category) + ": " + e.message;
    std::uint64_t count = 0;
    if (quiet.load() == 0 && worth_printing(line, count)) {
      const std::string times = count > 1 ? " (" + std::to_string(count) + " times so far)" : "";
      if (e.kind == flog::Log::Kind::Error) log::error("Fast DDS %s%s", line.c_str(), times.c_str());
      else log::warn("Fast DDS %s%s", line.c_str(), times.c_str());
    }
    std::lock_guard lock(recent_mutex());
    recent().push_back(line);
    while (recent().size() > 8) recent().pop_front();
  }
};

}  // namespace

void install_dds_log() {
  static std::once_flag once;
  std::call_once(once, [] {
    flog::Log::ClearConsumers();
    flog::Log::RegisterConsumer(std::make_unique<Consumer>());
    flog::Log::SetVerbosity(flog::Log::Kind::Warning);
  });
}

QuietDdsLog::QuietDdsLog() {
  flog::Log::Flush();  // what was logged before is printed as usual
  {
    std::lock_guard lock(recent_mutex());
    recent().clear();
  }
  ++quiet;
}

QuietDdsLog::~QuietDdsLog() {
  flog::Log::Flush();
  --quiet;
}

std::string recent_dds_messages() {
  flog::Log::Flush();
  std::lock_guard lock(recent_mutex());
  std::string out;
  for (const std::string& m : recent()) out += (out.empty() ? "" : "; ") + m;
  return out;
}

}  // namespace mmt::dds
