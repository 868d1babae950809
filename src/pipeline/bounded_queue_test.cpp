// BoundedQueue: order kept across threads, never more than its capacity held,
// close() wakes a blocked producer and a blocked consumer.
#include "pipeline/bounded_queue.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

namespace kcgmm::detail {
namespace {

TEST(BoundedQueue, KeepsOrderAndNeverHoldsMoreThanItsCapacity) {
  BoundedQueue<int> queue(3);
  std::atomic<int> pushed{0}, popped{0};
  int most_ahead = 0;
  std::thread producer([&] {
    for (int k = 0; k < 2000; ++k) {
      ASSERT_TRUE(queue.push(k));
      ++pushed;
    }
    queue.close();
  });
  std::vector<int> got;
  while (std::optional<int> item = queue.pop()) {
    got.push_back(*item);
    most_ahead = std::max(most_ahead, pushed.load() - ++popped);
  }
  producer.join();
  ASSERT_EQ(got.size(), 2000u);
  for (int k = 0; k < 2000; ++k) EXPECT_EQ(got[k], k);
  // Pushed but not yet popped: at most the 3 held plus the one being pushed.
  EXPECT_LE(most_ahead, 4);
}

TEST(BoundedQueue, CloseWakesABlockedProducerAndConsumer) {
  BoundedQueue<int> full(1);
  ASSERT_TRUE(full.push(1));
  bool accepted = true;
  std::thread producer([&] { accepted = full.push(2); });  // blocks: full
  BoundedQueue<int> empty(1);
  std::optional<int> got = 7;
  std::thread consumer([&] { got = empty.pop(); });  // blocks: empty
  full.close();
  empty.close();
  producer.join();
  consumer.join();
  EXPECT_FALSE(accepted);
  EXPECT_FALSE(got.has_value());
  EXPECT_EQ(full.pop(), 1);  // what it held is still handed out
  EXPECT_FALSE(full.pop().has_value());
}

}  // namespace
}  // namespace kcgmm::detail
