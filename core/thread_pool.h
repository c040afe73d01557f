// A fixed pool of worker threads for the collision service's parallel loops (issue 5).
//
// Contract: parallelFor(count, task) calls task(k) once for every k in [0, count), spread over
// the pool's threads (the calling thread is one of them), and returns when all have returned.
// Which thread runs which k is up to scheduling, so a task must write only to its own k's
// output: the callers make results a function of k alone, and combine them in k order, which
// is what keeps the service's results identical for any thread count. If tasks throw, the
// exception of the lowest k is rethrown (the others are dropped), again independent of
// scheduling. One parallelFor at a time per pool (the service calls it from one thread).
//
// std::thread rather than OpenMP: no compiler flag or runtime for a host program to match,
// and workers that sleep on a condition variable between steps instead of spinning.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace scatter {

class ThreadPool {
 public:
  // threads >= 1: threads - 1 workers are started; the caller of parallelFor is the last one.
  // A worker that finished a job polls for the next one for `spin` before it sleeps (and the
  // caller polls as long for the end of its job): the collision service's parallel passes of
  // one step come a fraction of a millisecond apart, and waking a sleeping thread costs 20 to
  // 180 us on the 2-core VM (measured), which made two threads no faster than one.
  explicit ThreadPool(int threads, std::chrono::microseconds spin = kDefaultSpin);
  static constexpr std::chrono::microseconds kDefaultSpin{2000};
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threadCount() const { return static_cast<int>(workers_.size()) + 1; }
  void parallelFor(int count, const std::function<void(int)>& task);
  // The same, with the index in [0, threadCount()) of the thread that runs k (the caller is
  // 0): for scratch of each thread's own, whose combination must not depend on which thread
  // ran which k (integer sums, say), since that is up to scheduling.
  void parallelForWithThread(int count, const std::function<void(int, int)>& task);

 private:
  void run(int count, const std::function<void(int)>* task,
           const std::function<void(int, int)>* taskWithThread);
  void workerLoop(int self);
  void runTasks(int self);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::chrono::microseconds spin_;
  // Bumped (under mutex_) for every parallelFor; polled by workers for spin_ before sleeping.
  std::atomic<std::uint64_t> generation_{0};
  bool stopping_ = false;  // under mutex_
  int sleepers_ = 0;       // workers waiting on wake_, under mutex_
  int inside_ = 0;         // workers between joining a job and leaving it, under mutex_
  // The current job, written under mutex_ while inside_ == 0 (no worker reads it then).
  const std::function<void(int)>* task_ = nullptr;  // or, when null, taskWithThread_
  const std::function<void(int, int)>* taskWithThread_ = nullptr;
  int count_ = 0;
  // Thread t (the caller is 0, worker w is w + 1) owns the block of tasks
  // [blockBegin(t), blockBegin(t + 1)): it runs its own block first, in order, then takes what
  // is left of the others'. So the same thread runs the same k in each parallel pass of a step
  // and from step to step, and a chunk's data stays in that thread's cache. (Taking tasks from
  // one shared counter gave each pass its own mapping. On the 2-vCPU VM, where a cache line
  // passed between the cores costs 230 ns, two threads then took 7-9% longer at 72,200 bodies;
  // docs/performance.md.)
  struct alignas(64) Cursor {
    std::atomic<int> next{0};
  };
  std::vector<Cursor> cursors_;  // per thread: the next k of its block
  int blockBegin(int t) const {
    return static_cast<int>(static_cast<long long>(count_) * t / threadCount());
  }
  std::atomic<int> completed_{0};  // tasks returned (or thrown)
  int failedAt_ = -1;              // under mutex_
  std::exception_ptr failure_;
};

// The thread count a CollisionSettings::threads value asks for: itself if >= 1, the
// hardware's concurrency (at least 1) for 0.
int resolvedThreadCount(int threads);

}  // namespace scatter
