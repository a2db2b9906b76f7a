#include "common/worker_pool.hpp"

#include "common/error.hpp"
#include "common/thread.hpp"

namespace mmt {

WorkerPool::WorkerPool(int threads) {
  MMT_THROW_UNLESS(threads >= 1 && threads <= 256, "WorkerPool: threads in [1, 256]");
  workers_.reserve(static_cast<std::size_t>(threads - 1));
  for (int k = 1; k < threads; ++k) workers_.emplace_back([this, k] { work(k); });
}

WorkerPool::~WorkerPool() {
  stop_.store(true, std::memory_order_release);
  generation_.fetch_add(1, std::memory_order_acq_rel);
  generation_.notify_all();
  for (auto& t : workers_) t.join();
}

void WorkerPool::run_impl(int n, Job job, void* context) {
  const int parts = threads();
  if (parts == 1 || n < parts) {
    if (n > 0) job(context, 0, n);
    return;
  }
  job_ = job;
  context_ = context;
  n_ = n;
  remaining_.store(parts - 1, std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_acq_rel);
  generation_.notify_all();
  job(context, 0, chunk_begin(n, parts, 1));
  for (int left = remaining_.load(std::memory_order_acquire); left != 0; left = remaining_.load(std::memory_order_acquire))
    remaining_.wait(left, std::memory_order_acquire);
}

void WorkerPool::work(int index) {
  set_thread_name("mmt-worker");
  std::uint64_t seen = 0;
  for (;;) {
    generation_.wait(seen, std::memory_order_acquire);
    seen = generation_.load(std::memory_order_acquire);
    if (stop_.load(std::memory_order_acquire)) return;
    const int parts = threads();
    job_(context_, chunk_begin(n_, parts, index), chunk_begin(n_, parts, index + 1));
    if (remaining_.fetch_sub(1, std::memory_order_acq_rel) == 1) remaining_.notify_one();
  }
}

}  // namespace mmt
