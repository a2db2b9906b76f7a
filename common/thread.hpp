#pragma once
// Thread set-up for real-time loops.
#include <string>

namespace mmt {
//! Tries SCHED_FIFO at `priority` for the calling thread. Returns an empty string on success, else the reason.
std::string try_realtime_priority(int priority);
//! Names the calling thread (shown by top/gdb); truncated to 15 characters.
void set_thread_name(const char* name);
}  // namespace mmt
