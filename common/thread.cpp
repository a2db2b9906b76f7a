#include "common/thread.hpp"

#include <pthread.h>
#include <sched.h>

#include <cstring>

namespace mmt {

std::string try_realtime_priority(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  return rc == 0 ? std::string{} : std::string(std::strerror(rc));
}

void set_thread_name(const char* name) {
  char buf[16] = {};
  std::strncpy(buf, name, sizeof(buf) - 1);
  pthread_setname_np(pthread_self(), buf);
}

}  // namespace mmt
