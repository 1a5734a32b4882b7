#include "core/parallel.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>

namespace cranebench {

unsigned DefaultJobs() {
  return std::max(1u, std::thread::hardware_concurrency());
}

std::vector<std::size_t> StartOrder(std::size_t task_count, const std::vector<double>& cost) {
  if (!cost.empty() && cost.size() != task_count) {
    throw std::invalid_argument("RunOrdered: " + std::to_string(cost.size()) + " costs for " +
                                std::to_string(task_count) + " tasks");
  }
  std::vector<std::size_t> order(task_count);
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (!cost.empty()) {
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return cost[a] > cost[b]; });
  }
  return order;
}

namespace {

// The pool's shared state; every member is guarded by `mutex`.
class OrderedPool {
 public:
  OrderedPool(std::size_t task_count, const std::function<void(std::size_t)>& task,
              const std::function<void(std::size_t)>& on_complete,
              const OrderedRunOptions& options)
      : n_(task_count),
        task_(task),
        on_complete_(on_complete),
        options_(options),
        order_(StartOrder(task_count, options.cost)),
        started_(task_count, 0),
        done_(task_count, 0) {}

  // Runs tasks until none is left, the pool aborted or `stop` said so. With inline_completions
  // (one worker) it also completes every task that is next in order after each of its tasks.
  void Work(bool inline_completions) {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!abort_) {
      const std::optional<std::size_t> next = Pick(lock);
      if (!next) break;
      const std::size_t i = *next;
      started_[i] = 1;
      ++started_count_;
      if (!CallUnlocked(lock, task_, i)) break;
      done_[i] = 1;
      if (inline_completions) {
        Complete(lock);
      } else {
        completion_needed_.notify_one();
      }
    }
    --active_workers_;
    completion_needed_.notify_one();  // the completion thread may be waiting for this worker
  }

  // The completion thread: completes tasks in order as they finish, until every task is
  // completed or none can be anymore (all workers gone, the next one unfinished) or the pool
  // aborted.
  void CompleteUntilDone() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      Complete(lock);
      if (abort_ || completed_ == n_) return;
      if (active_workers_ == 0 && !done_[completed_]) return;
      completion_needed_.wait(lock);
    }
  }

  void SetWorkers(std::size_t count) {
    std::lock_guard<std::mutex> lock(mutex_);
    active_workers_ = count;
  }

  // Records a failure outside the tasks and callbacks (a thread that could not be created).
  void Abort(std::exception_ptr failure) {
    std::lock_guard<std::mutex> lock(mutex_);
    Fail(std::move(failure));
  }

  void RethrowFailure() const {
    if (error_) std::rethrow_exception(error_);
  }

 private:
  // The next task to start, or nothing when no task will start anymore. Waits (the lock released)
  // while every remaining task is held back by the window.
  std::optional<std::size_t> Pick(std::unique_lock<std::mutex>& lock) {
    while (true) {
      if (abort_ || started_count_ == n_) return std::nullopt;
      if (options_.stop) {
        // Polled without the lock: it is the caller's code.
        lock.unlock();
        const bool stopping = options_.stop();
        lock.lock();
        if (stopping || abort_) return std::nullopt;
      }
      if (options_.max_in_flight == 0) {
        // Everything may start: the costliest unstarted task is the next in the start order.
        while (cursor_ < n_ && started_[order_[cursor_]]) ++cursor_;
        if (cursor_ < n_) return order_[cursor_];
        return std::nullopt;
      }
      // The window: tasks completed_ .. completed_ + max_in_flight − 1. The next task to complete
      // is always in it, so a free worker can take it if it is unstarted: the window moves.
      const std::size_t end = std::min(n_, completed_ + options_.max_in_flight);
      std::optional<std::size_t> best;
      for (std::size_t i = completed_; i < end; ++i) {
        if (started_[i]) continue;
        if (!best || (!options_.cost.empty() && options_.cost[i] > options_.cost[*best])) best = i;
      }
      if (best) return best;
      // Held back: wait for the window to move. Timed, so that `stop` keeps being polled.
      window_moved_.wait_for(lock, std::chrono::milliseconds(50));
    }
  }

  // Runs the callbacks of every finished task that is next in order, without holding the lock
  // during a callback (the workers go on meanwhile). Only one thread ever calls this.
  void Complete(std::unique_lock<std::mutex>& lock) {
    while (!abort_ && completed_ < n_ && done_[completed_]) {
      if (!CallUnlocked(lock, on_complete_, completed_)) return;
      ++completed_;
      window_moved_.notify_all();
    }
  }

  // Calls fn(i) with the lock released; false (the pool aborted) when it threw.
  bool CallUnlocked(std::unique_lock<std::mutex>& lock, const std::function<void(std::size_t)>& fn,
                    std::size_t i) {
    lock.unlock();
    std::exception_ptr failure;
    try {
      fn(i);
    } catch (...) {
      failure = std::current_exception();
    }
    lock.lock();
    if (!failure) return true;
    Fail(std::move(failure));
    return false;
  }

  void Fail(std::exception_ptr failure) {
    if (!error_) error_ = std::move(failure);
    abort_ = true;
    window_moved_.notify_all();
    completion_needed_.notify_one();
  }

  const std::size_t n_;
  const std::function<void(std::size_t)>& task_;
  const std::function<void(std::size_t)>& on_complete_;
  const OrderedRunOptions& options_;
  const std::vector<std::size_t> order_;

  std::mutex mutex_;
  std::condition_variable window_moved_;       // a task completed, or the pool aborted
  std::condition_variable completion_needed_;  // a task finished, a worker left, or abort
  std::vector<char> started_, done_;
  std::size_t started_count_ = 0;
  std::size_t cursor_ = 0;     // order_[0 .. cursor_) are started (the no-window case)
  std::size_t completed_ = 0;  // tasks 0 .. completed_ − 1 have had their callback
  std::size_t active_workers_ = 1;
  bool abort_ = false;
  std::exception_ptr error_;
};

}  // namespace

void RunOrdered(std::size_t task_count, unsigned jobs, const std::function<void(std::size_t)>& task,
                const std::function<void(std::size_t)>& on_complete,
                const OrderedRunOptions& options) {
  if (jobs == 0) jobs = DefaultJobs();
  jobs = static_cast<unsigned>(std::min<std::size_t>(jobs, std::max<std::size_t>(task_count, 1)));
  OrderedPool pool(task_count, task, on_complete, options);
  if (jobs <= 1) {
    pool.Work(/*inline_completions=*/true);
  } else {
    pool.SetWorkers(jobs);
    std::vector<std::thread> threads;
    threads.reserve(jobs + 1);
    try {
      for (unsigned j = 0; j < jobs; ++j) {
        threads.emplace_back([&pool] { pool.Work(/*inline_completions=*/false); });
      }
      threads.emplace_back([&pool] { pool.CompleteUntilDone(); });
    } catch (...) {
      // The threads already running must be joined, not destroyed joinable (std::terminate); the
      // abort makes each of them return.
      pool.Abort(std::current_exception());
    }
    for (std::thread& t : threads) t.join();
  }
  pool.RethrowFailure();
}

void RunOrdered(std::size_t task_count, unsigned jobs, const std::function<void(std::size_t)>& task,
                const std::function<void(std::size_t)>& on_complete,
                const std::function<bool()>& stop) {
  OrderedRunOptions options;
  options.stop = stop;
  RunOrdered(task_count, jobs, task, on_complete, options);
}

}  // namespace cranebench
