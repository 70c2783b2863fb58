// A fixed pool of worker threads for data-parallel loops. parallel_for hands
// out task indices dynamically; results never depend on which thread runs a
// task (every task writes its own outputs), so they are identical for every
// thread count. No heap allocation per call.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <thread>
#include <vector>

namespace dome {

class ThreadPool {
 public:
  // threads <= 0: one per hardware thread.
  explicit ThreadPool(int threads = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }

  // Calls fn(task, thread) for task in [0, tasks); thread in [0, size()).
  // The calling thread takes part as thread 0. Not reentrant.
  template <typename Fn>
  void parallel_for(int tasks, Fn&& fn) {
    if (tasks <= 0) return;
    if (workers_.empty() || tasks == 1) {
      for (int t = 0; t < tasks; ++t) fn(t, 0);
      return;
    }
    run(tasks, &fn,
        [](void* ctx, int task, int thread) { (*static_cast<Fn*>(ctx))(task, thread); });
  }

  static int hardware_threads();

 private:
  using Trampoline = void (*)(void*, int, int);
  void run(int tasks, void* ctx, Trampoline call);
  void worker_loop(int thread);
  void drain(int thread);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  void* ctx_ = nullptr;
  Trampoline call_ = nullptr;
  int tasks_ = 0;
  std::atomic<int> next_{0};
  int busy_ = 0;
  unsigned generation_ = 0;
  bool stop_ = false;
};

}  // namespace dome
