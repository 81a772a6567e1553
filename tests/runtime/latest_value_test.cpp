#include "persona/runtime/latest_value.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace persona::runtime {
namespace {

TEST(LatestValue, GivesNothingBeforeThePublishAndOnlyTheNewestAfter) {
  LatestValue<int> v;
  EXPECT_FALSE(v.take());
  v.publish(1);
  v.publish(2);
  v.publish(3);
  auto got = v.take();
  ASSERT_TRUE(got);
  EXPECT_EQ(*got, 3);
  EXPECT_FALSE(v.take()) << "a value is taken once";
  v.publish(4);
  EXPECT_EQ(v.take().value_or(-1), 4);
}

// A writer and a reader at full speed: the reader sees whole values (never half of one write and half
// of another) in the order they were written.
TEST(LatestValue, AReaderAndAWriterOnTwoThreadsSeeWholeValuesInOrder) {
  struct Pair {
    long a = 0, b = 0;
  };
  LatestValue<Pair> v;
  constexpr long kWrites = 200000;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (long i = 1; i <= kWrites; ++i) v.publish(Pair{i, -i});
    done = true;
  });
  long last = 0, torn = 0, backwards = 0, reads = 0;
  while (!done || last < kWrites) {
    if (auto p = v.take()) {
      ++reads;
      if (p->a != -p->b) ++torn;
      if (p->a <= last) ++backwards;
      last = p->a;
    }
  }
  writer.join();
  EXPECT_EQ(torn, 0);
  EXPECT_EQ(backwards, 0);
  EXPECT_EQ(last, kWrites) << "the last value written is the last one read";
  EXPECT_GT(reads, 0);
}

}  // namespace
}  // namespace persona::runtime
