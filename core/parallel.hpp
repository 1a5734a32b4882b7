// A fixed pool of worker threads over independent tasks 0..n−1, with results handed back in task
// order: task i's completion callback runs only after those of 0..i−1, one at a time. So anything
// the callback writes (HDF5, tables) comes out in the same order for any number of workers and any
// start order, and never concurrently.
//
// Where the callbacks run: with one worker, on the calling thread between tasks (plain sequential
// execution); with more, on a completion thread of their own, so that a worker that finishes a
// task goes straight on to the next one instead of writing, or waiting for another worker's write.
// The completion thread sleeps while there is nothing to complete: callbacks should be short (the
// batch does its heavy output work, compression, in the tasks).
//
// Start order: among the tasks allowed to start, the one with the largest estimated cost first
// (ties: the lowest index), so that a long task does not start last and leave the other workers
// idle at the end. Without costs, tasks start in index order.
//
// Tasks must be independent and must not throw (a task that can fail returns its failure as data);
// an exception escaping a task or callback is captured and rethrown from RunOrdered after the pool
// has drained, and no further tasks are started or completed.
#pragma once

#include <cstddef>
#include <functional>
#include <thread>
#include <vector>

namespace cranebench {

struct OrderedRunOptions {
  // Estimated cost of each task (any unit; empty = all equal), only used to choose the start order.
  std::vector<double> cost;
  // At most this many tasks are in flight (started, and not yet completed), 0 = no limit: task i
  // may start only while i < (number of completed tasks) + max_in_flight. The task next in
  // completion order is always allowed, so the window always moves. Bounds the memory of results
  // waiting for their turn.
  std::size_t max_in_flight = 0;
  // Polled before each task starts (and while a worker waits for the window, every 50 ms: a
  // signal handler cannot notify): when it returns true no new task starts. The completed tasks
  // are then a prefix 0..k−1 of the task list; tasks finished after a gap are never completed.
  std::function<bool()> stop;
};

// jobs = 0 means std::thread::hardware_concurrency() (at least 1), and never more workers than
// tasks.
void RunOrdered(std::size_t task_count, unsigned jobs, const std::function<void(std::size_t)>& task,
                const std::function<void(std::size_t)>& on_complete,
                const OrderedRunOptions& options);

// In index order, no window; `stop` (may be null) as in OrderedRunOptions.
void RunOrdered(std::size_t task_count, unsigned jobs, const std::function<void(std::size_t)>& task,
                const std::function<void(std::size_t)>& on_complete,
                const std::function<bool()>& stop = nullptr);

// The order in which RunOrdered starts tasks when nothing holds them back (no window, one worker):
// by decreasing cost, ties by index. Exposed for tests and for callers that log the schedule.
std::vector<std::size_t> StartOrder(std::size_t task_count, const std::vector<double>& cost);

unsigned DefaultJobs();

}  // namespace cranebench
