// The ordered worker pool behind `cranebench run`: completion callbacks in task order and one at a
// time for any number of workers, exceptions surfaced, stop honoured; costliest tasks first within
// the in-flight window; callbacks off the workers.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "core/parallel.hpp"

namespace cranebench {
namespace {

TEST(RunOrdered, CompletesInTaskOrderOneAtATimeForAnyJobCount) {
  for (unsigned jobs : {1u, 2u, 4u, 16u}) {
    const std::size_t n = 50;
    std::vector<int> results(n, -1);
    std::vector<std::size_t> order;
    std::atomic<int> in_callback{0};
    RunOrdered(
        n, jobs,
        [&](std::size_t i) {
          // Uneven task lengths so tasks finish out of order.
          std::this_thread::sleep_for(std::chrono::microseconds((n - i) % 7 * 200));
          results[i] = static_cast<int>(i * i);
        },
        [&](std::size_t i) {
          EXPECT_EQ(in_callback.fetch_add(1), 0) << "callbacks overlapped";
          EXPECT_EQ(results[i], static_cast<int>(i * i)) << "callback before its task finished";
          order.push_back(i);
          in_callback.fetch_sub(1);
        });
    ASSERT_EQ(order.size(), n) << "jobs " << jobs;
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(order[i], i) << "jobs " << jobs;
  }
}

TEST(RunOrdered, ATaskExceptionIsRethrownAfterThePoolDrains) {
  // One worker: exactly the tasks up to the failing one start, and none completes after it.
  {
    int started = 0;
    std::vector<std::size_t> completed;
    EXPECT_THROW(RunOrdered(
                     100, 1,
                     [&](std::size_t i) {
                       ++started;
                       if (i == 3) throw std::runtime_error("task 3");
                     },
                     [&](std::size_t i) { completed.push_back(i); }),
                 std::runtime_error);
    EXPECT_EQ(started, 4);
    EXPECT_EQ(completed, (std::vector<std::size_t>{0, 1, 2}));
  }
  // Two workers: every task after the failing one holds its worker until task 3 has thrown and then
  // for a further 200 ms, ample time for the pool to record the failure. At most one such task (the
  // one the other worker took, index 4) can have started; without the abort check the other worker
  // would go on to start all 100.
  {
    std::atomic<int> started{0};
    std::atomic<bool> thrown{false};
    EXPECT_THROW(RunOrdered(
                     100, 2,
                     [&](std::size_t i) {
                       started.fetch_add(1);
                       if (i == 3) {
                         thrown = true;
                         throw std::runtime_error("task 3");
                       }
                       if (i > 3) {
                         while (!thrown.load()) std::this_thread::yield();
                         std::this_thread::sleep_for(std::chrono::milliseconds(200));
                       }
                     },
                     [](std::size_t) {}),
                 std::runtime_error);
    EXPECT_LE(started.load(), 5) << "no new task may start after a failure";
  }
}

TEST(RunOrdered, StopPreventsNewTasksAndKeepsACompletedPrefix) {
  std::atomic<bool> stop{false};
  std::vector<std::size_t> completed;
  RunOrdered(
      100, 2,
      [&](std::size_t i) {
        if (i == 10) stop = true;
      },
      [&](std::size_t i) { completed.push_back(i); }, [&] { return stop.load(); });
  ASSERT_LT(completed.size(), 100u);
  ASSERT_GE(completed.size(), 11u);
  for (std::size_t i = 0; i < completed.size(); ++i) EXPECT_EQ(completed[i], i);
}

TEST(RunOrdered, StartOrderIsByDecreasingCostThenIndex) {
  EXPECT_EQ(StartOrder(5, {}), (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(StartOrder(5, {1, 5, 3, 5, 2}), (std::vector<std::size_t>{1, 3, 2, 4, 0}));
  EXPECT_THROW(StartOrder(3, {1, 2}), std::invalid_argument);
}

// One worker makes the schedule deterministic: the order in which tasks start is exactly the
// scheduler's choice, and the callbacks still come in task order.
TEST(RunOrdered, OneWorkerStartsTheCostliestAllowedTaskFirstAndCompletesInTaskOrder) {
  const std::vector<double> cost = {1, 5, 3, 5, 2};
  for (const std::size_t window : {std::size_t{0}, std::size_t{2}}) {
    std::vector<std::size_t> starts, completions;
    OrderedRunOptions options;
    options.cost = cost;
    options.max_in_flight = window;
    RunOrdered(
        cost.size(), 1, [&](std::size_t i) { starts.push_back(i); },
        [&](std::size_t i) { completions.push_back(i); }, options);
    // No window: the global order by cost. Window 2: the costlier of tasks {0, 1}, then the other,
    // then the costlier of {2, 3}, ...
    EXPECT_EQ(starts, window == 0 ? (std::vector<std::size_t>{1, 3, 2, 4, 0})
                                  : (std::vector<std::size_t>{1, 0, 3, 2, 4}))
        << "window " << window;
    EXPECT_EQ(completions, (std::vector<std::size_t>{0, 1, 2, 3, 4})) << "window " << window;
  }
}

// Two workers: the first two tasks to start are the two costliest of the window (each of them waits
// until both have started, so neither worker can run ahead), no task ever starts outside the
// window, and the callbacks come in task order, one at a time.
TEST(RunOrdered, TwoWorkersStartTheCostliestFirstAndKeepTheWindow) {
  const std::vector<double> cost = {1, 2, 9, 4, 8, 3, 7, 5, 6, 0, 2, 1};
  const std::size_t window = 4;
  std::mutex mutex;
  std::vector<std::size_t> starts;
  std::size_t completed = 0, max_ahead = 0;
  std::atomic<int> started{0}, in_callback{0};
  std::vector<std::size_t> completions;
  OrderedRunOptions options;
  options.cost = cost;
  options.max_in_flight = window;
  RunOrdered(
      cost.size(), 2,
      [&](std::size_t i) {
        {
          std::lock_guard<std::mutex> lock(mutex);
          starts.push_back(i);
          max_ahead = std::max(max_ahead, i - completed + 1);  // window slots this start needs
        }
        if (started.fetch_add(1) < 2) {
          const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
          while (started.load() < 2 && std::chrono::steady_clock::now() < until) {
            std::this_thread::yield();
          }
        }
      },
      [&](std::size_t i) {
        EXPECT_EQ(in_callback.fetch_add(1), 0) << "callbacks overlapped";
        completions.push_back(i);
        {
          std::lock_guard<std::mutex> lock(mutex);
          completed = i + 1;
        }
        in_callback.fetch_sub(1);
      },
      options);
  ASSERT_EQ(starts.size(), cost.size());
  // Window {0, 1, 2, 3} at the start: costs 1, 2, 9, 4.
  EXPECT_EQ(std::set<std::size_t>(starts.begin(), starts.begin() + 2),
            (std::set<std::size_t>{2, 3}));
  EXPECT_LE(max_ahead, window);
  std::vector<std::size_t> in_order(cost.size());
  for (std::size_t i = 0; i < in_order.size(); ++i) in_order[i] = i;
  EXPECT_EQ(completions, in_order);
}

// With two or more workers the callbacks run on a thread of their own: a slow callback holds no
// worker. The first callback waits until tasks 1..5 have all finished; if a worker were running
// it (or blocked behind it), at most one more task could finish and the wait would run out.
TEST(RunOrdered, CallbacksDoNotHoldTheWorkers) {
  const std::size_t n = 6;
  std::mutex mutex;
  std::set<std::thread::id> task_threads, callback_threads;
  std::atomic<std::size_t> finished_after_first{0};
  bool waited_out = false;
  RunOrdered(
      n, 2,
      [&](std::size_t i) {
        {
          std::lock_guard<std::mutex> lock(mutex);
          task_threads.insert(std::this_thread::get_id());
        }
        if (i > 0) finished_after_first.fetch_add(1);
      },
      [&](std::size_t i) {
        {
          std::lock_guard<std::mutex> lock(mutex);
          callback_threads.insert(std::this_thread::get_id());
        }
        if (i != 0) return;
        const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
        while (finished_after_first.load() < n - 1 && std::chrono::steady_clock::now() < until) {
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        waited_out = finished_after_first.load() < n - 1;
      });
  EXPECT_FALSE(waited_out) << "the workers stalled while a callback ran";
  ASSERT_EQ(callback_threads.size(), 1u);
  EXPECT_EQ(task_threads.count(*callback_threads.begin()), 0u);
  EXPECT_EQ(callback_threads.count(std::this_thread::get_id()), 0u);

  // One worker: everything on the calling thread, as a plain loop would.
  std::set<std::thread::id> threads;
  RunOrdered(
      3, 1, [&](std::size_t) { threads.insert(std::this_thread::get_id()); },
      [&](std::size_t) { threads.insert(std::this_thread::get_id()); });
  EXPECT_EQ(threads, std::set<std::thread::id>{std::this_thread::get_id()});
}

// A stopped pool with a window: the tasks waiting for the window never start, and what completed is
// a prefix. Task 0 holds its worker until stop is set; the other worker fills the window (1, 2, 3)
// and then waits, polling stop.
TEST(RunOrdered, StopWhileWaitingForTheWindowStartsNothingMore) {
  std::atomic<bool> stop{false};
  std::atomic<int> started{0};
  std::vector<std::size_t> completed;
  OrderedRunOptions options;
  options.max_in_flight = 4;
  options.stop = [&] { return stop.load(); };
  RunOrdered(
      20, 2,
      [&](std::size_t i) {
        started.fetch_add(1);
        if (i != 0) return;
        const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
        while (started.load() < 4 && std::chrono::steady_clock::now() < until) {
          std::this_thread::yield();
        }
        stop = true;
      },
      [&](std::size_t i) { completed.push_back(i); }, options);
  EXPECT_EQ(started.load(), 4);
  EXPECT_EQ(completed, (std::vector<std::size_t>{0, 1, 2, 3}));
}

TEST(RunOrdered, ZeroTasksAndDefaultJobs) {
  int calls = 0;
  RunOrdered(0, 0, [&](std::size_t) { ++calls; }, [&](std::size_t) { ++calls; });
  EXPECT_EQ(calls, 0);
  EXPECT_GE(DefaultJobs(), 1u);
}

}  // namespace
}  // namespace cranebench
