// internal::ParallelFor, the thread pool of the load sweep and `bigrasp validate`.

#include "bigrasp/plugin/internal/parallel_for.h"

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace bigrasp::plugin::internal {
namespace {

TEST(ParallelForTest, EveryIndexRunsOnceWhateverTheJobs) {
  for (int jobs : {1, 2, 3, 8, 100}) {
    std::vector<std::atomic<int>> calls(37);
    ParallelFor(37, jobs, [&](int i) { ++calls[i]; });
    for (int i = 0; i < 37; ++i) EXPECT_EQ(calls[i], 1) << "jobs " << jobs << ", index " << i;
  }
}

TEST(ParallelForTest, OneJobRunsInOrderOnTheCallingThread) {
  std::vector<int> order;
  const std::thread::id caller = std::this_thread::get_id();
  bool same_thread = true;
  ParallelFor(5, 1, [&](int i) {
    order.push_back(i);
    same_thread = same_thread && std::this_thread::get_id() == caller;
  });
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_TRUE(same_thread);
}

TEST(ParallelForTest, UsesAtMostJobsThreadsAndNotMoreThanTheWork) {
  std::mutex m;
  std::set<std::thread::id> threads;
  // Each call waits until four calls have started, so a pool of four must run them together.
  std::atomic<int> started{0};
  ParallelFor(4, 8, [&](int) {
    ++started;
    while (started < 4) std::this_thread::yield();
    std::lock_guard<std::mutex> lock(m);
    threads.insert(std::this_thread::get_id());
  });
  EXPECT_EQ(threads.size(), 4u);  // min(jobs, count) = 4
}

TEST(ParallelForTest, AllRunAndTheSmallestFailingIndexIsRethrown) {
  std::vector<std::atomic<int>> calls(10);
  try {
    ParallelFor(10, 3, [&](int i) {
      ++calls[i];
      if (i == 7 || i == 4) throw std::runtime_error("index " + std::to_string(i));
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "index 4");
  }
  for (int i = 0; i < 10; ++i) EXPECT_EQ(calls[i], 1) << i;
}

TEST(ParallelForTest, NoWorkIsNoCall) {
  int calls = 0;
  ParallelFor(0, 4, [&](int) { ++calls; });
  ParallelFor(-1, 4, [&](int) { ++calls; });
  EXPECT_EQ(calls, 0);
}

}  // namespace
}  // namespace bigrasp::plugin::internal
