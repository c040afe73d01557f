#include "core/thread_pool.h"

#include <algorithm>
#include <chrono>

namespace scatter {

namespace {

inline void relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#else
  std::this_thread::yield();
#endif
}

template <class Ready>
bool spinUntil(std::chrono::microseconds spin, Ready ready) {
  const auto end = std::chrono::steady_clock::now() + spin;
  for (int i = 0;; ++i) {
    if (ready()) return true;
    relax();
    if ((i & 63) == 63 && std::chrono::steady_clock::now() > end) return ready();
  }
}

}  // namespace

ThreadPool::ThreadPool(int threads, std::chrono::microseconds spin) : spin_(spin) {
  const int workers = std::max(threads, 1) - 1;
  cursors_ = std::vector<Cursor>(static_cast<std::size_t>(workers + 1));
  workers_.reserve(static_cast<std::size_t>(workers));
  for (int w = 0; w < workers; ++w) workers_.emplace_back([this, w] { workerLoop(w + 1); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    generation_.fetch_add(1, std::memory_order_release);
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void ThreadPool::workerLoop(int self) {
  std::uint64_t seen = 0;
  for (;;) {
    spinUntil(spin_, [&] { return generation_.load(std::memory_order_acquire) != seen; });
    {
      std::unique_lock lock(mutex_);
      if (generation_.load(std::memory_order_relaxed) == seen && !stopping_) {
        ++sleepers_;
        wake_.wait(
            lock, [&] { return stopping_ || generation_.load(std::memory_order_relaxed) != seen; });
        --sleepers_;
      }
      if (stopping_) return;
      seen = generation_.load(std::memory_order_relaxed);
      ++inside_;  // the job's fields stay as they are until this worker leaves
    }
    runTasks(self);
    {
      std::lock_guard lock(mutex_);
      --inside_;
    }
  }
}

void ThreadPool::runTasks(int self) {
  const int threads = threadCount();
  for (int b = 0; b < threads; ++b) {
    const int block = (self + b) % threads;
    std::atomic<int>& next = cursors_[static_cast<std::size_t>(block)].next;
    const int end = blockBegin(block + 1);
    for (;;) {
      // A block that is done is only read: with many threads, each looks at every block once
      // a job, and a write there would pull the line from every other core.
      if (next.load(std::memory_order_relaxed) >= end) break;
      const int k = next.fetch_add(1, std::memory_order_relaxed);
      if (k >= end) break;
      try {
        if (task_)
          (*task_)(k);
        else
          (*taskWithThread_)(k, self);
      } catch (...) {
        std::lock_guard lock(mutex_);
        if (failedAt_ < 0 || k < failedAt_) {
          failedAt_ = k;
          failure_ = std::current_exception();
        }
      }
      if (completed_.fetch_add(1, std::memory_order_acq_rel) + 1 == count_) {
        std::lock_guard lock(mutex_);  // the caller may be waiting on done_
        done_.notify_one();
      }
    }
  }
}

void ThreadPool::parallelFor(int count, const std::function<void(int)>& task) {
  run(count, &task, nullptr);
}

void ThreadPool::parallelForWithThread(int count,
                                       const std::function<void(int, int)>& task) {
  run(count, nullptr, &task);
}

void ThreadPool::run(int count, const std::function<void(int)>* task,
                     const std::function<void(int, int)>* taskWithThread) {
  if (count <= 0) return;
  if (workers_.empty() || count == 1) {
    for (int k = 0; k < count; ++k) task ? (*task)(k) : (*taskWithThread)(k, 0);
    return;
  }
  // A worker still leaving the last job (it found no task left) must be out before the job's
  // fields change.
  std::unique_lock lock(mutex_);
  while (inside_ > 0) {
    lock.unlock();
    relax();
    lock.lock();
  }
  task_ = task;
  taskWithThread_ = taskWithThread;
  count_ = count;
  for (int t = 0; t < threadCount(); ++t)
    cursors_[static_cast<std::size_t>(t)].next.store(blockBegin(t), std::memory_order_relaxed);
  completed_.store(0, std::memory_order_relaxed);
  failedAt_ = -1;
  failure_ = nullptr;
  generation_.fetch_add(1, std::memory_order_release);
  const bool anySleeping = sleepers_ > 0;
  lock.unlock();
  if (anySleeping) wake_.notify_all();
  runTasks(0);
  // Every task has returned once completed_ == count (the workers that joined may still be
  // on their way out; the next parallelFor waits for them).
  const auto allDone = [&] { return completed_.load(std::memory_order_acquire) == count; };
  lock.lock();
  if (!allDone()) {
    lock.unlock();
    if (!spinUntil(spin_, allDone)) {
      lock.lock();
      done_.wait(lock, allDone);
      lock.unlock();
    }
    lock.lock();
  }
  std::exception_ptr failure = failure_;
  failure_ = nullptr;
  lock.unlock();
  if (failure) std::rethrow_exception(failure);
}

int resolvedThreadCount(int threads) {
  if (threads >= 1) return threads;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

}  // namespace scatter
