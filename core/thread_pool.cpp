#include "core/thread_pool.h"

#include <algorithm>

namespace scatter {

ThreadPool::ThreadPool(int threads) {
  const int workers = std::max(threads, 1) - 1;
  workers_.reserve(static_cast<std::size_t>(workers));
  for (int w = 0; w < workers; ++w) workers_.emplace_back([this] { workerLoop(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void ThreadPool::workerLoop() {
  std::uint64_t seen = 0;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || generation_ != seen; });
      if (stopping_) return;
      seen = generation_;
    }
    runTasks();
    {
      std::lock_guard lock(mutex_);
      if (--busyWorkers_ == 0) done_.notify_one();
    }
  }
}

void ThreadPool::runTasks() {
  for (;;) {
    int k;
    {
      // The tasks are coarse (thousands of bodies each), so a lock per task costs nothing
      // measurable and keeps the hand-out simple.
      std::lock_guard lock(mutex_);
      if (next_ >= count_) return;
      k = next_++;
    }
    try {
      (*task_)(k);
    } catch (...) {
      std::lock_guard lock(mutex_);
      if (failedAt_ < 0 || k < failedAt_) {
        failedAt_ = k;
        failure_ = std::current_exception();
      }
    }
  }
}

void ThreadPool::parallelFor(int count, const std::function<void(int)>& task) {
  if (count <= 0) return;
  if (workers_.empty() || count == 1) {
    for (int k = 0; k < count; ++k) task(k);
    return;
  }
  {
    std::lock_guard lock(mutex_);
    task_ = &task;
    count_ = count;
    next_ = 0;
    failedAt_ = -1;
    failure_ = nullptr;
    busyWorkers_ = static_cast<int>(workers_.size());
    ++generation_;
  }
  wake_.notify_all();
  runTasks();
  std::exception_ptr failure;
  {
    std::unique_lock lock(mutex_);
    done_.wait(lock, [&] { return busyWorkers_ == 0; });
    task_ = nullptr;
    failure = failure_;
    failure_ = nullptr;
  }
  if (failure) std::rethrow_exception(failure);
}

int resolvedThreadCount(int threads) {
  if (threads >= 1) return threads;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

}  // namespace scatter
