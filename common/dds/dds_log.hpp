#pragma once
// Fast DDS's own log, in our words: its warnings and errors reach stderr through our log ("warning: Fast DDS
// CATEGORY: message", no ANSI colour codes), and the latest few are kept so that an error of ours can quote what
// Fast DDS said instead of pointing "above". Installed once, before the first participant or XML load.
#include <string>

namespace mmt::dds {

//! Replaces Fast DDS's stdout consumer (idempotent, thread-safe).
void install_dds_log();
//! While one lives, Fast DDS's messages are only kept, not printed: the caller quotes them in its own error.
class QuietDdsLog {
 public:
  QuietDdsLog();
  ~QuietDdsLog();
  QuietDdsLog(const QuietDdsLog&) = delete;
  QuietDdsLog& operator=(const QuietDdsLog&) = delete;
};
//! What Fast DDS reported most recently (errors and warnings, oldest first, "; "-joined; empty when nothing),
//! after flushing its asynchronous log thread.
std::string recent_dds_messages();

}  // namespace mmt::dds
