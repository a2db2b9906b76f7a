#pragma once
// WorkerPool: fork-join over persistent threads for the tracker's data-parallel loops. run(n, f) splits [0, n)
// into one contiguous chunk per thread, runs the first chunk on the caller and returns when every chunk is done.
// After construction nothing allocates or locks: the job is a function pointer and a context (no std::function),
// threads wake and report through C++20 atomic wait/notify (futexes), and none is created per call. This is
// what OpenMP did here before, minus libgomp's per-region team allocation (caught by the allocation tests).
// One caller at a time; run() must not be called from inside a job.
#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

namespace mmt {

class WorkerPool {
 public:
  //! `threads` in [1, 256]: the caller plus threads − 1 workers. Throws ConfigError otherwise.
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  //! Calls f(begin, end) on disjoint chunks covering [0, n), in parallel; returns when all are done.
  template <typename F>
  void run(int n, F&& f) {
    run_impl(n, &invoke<std::remove_reference_t<F>>, &f);
  }

 private:
  using Job = void (*)(void* context, int begin, int end);
  template <typename F>
  static void invoke(void* context, int begin, int end) {
    (*static_cast<F*>(context))(begin, end);
  }
  void run_impl(int n, Job job, void* context);
  void work(int index);
  static int chunk_begin(int n, int parts, int k) {
    return static_cast<int>(static_cast<std::int64_t>(n) * k / parts);
  }

  std::vector<std::thread> workers_;
  std::atomic<std::uint64_t> generation_{0};  // bumped per run(); workers wait for it to change
  std::atomic<int> remaining_{0};             // workers still busy with this generation
  std::atomic<bool> stop_{false};
  Job job_ = nullptr;  // written before generation_ is bumped (release), read after (acquire)
  void* context_ = nullptr;
  int n_ = 0;
};

}  // namespace mmt
