#pragma once
// A latest-value-wins triple buffer: one writer publishes values, one reader takes the newest. Neither
// ever waits for the other (no lock; one atomic exchange each), so the render thread reading the face
// never blocks on the tracker writing it. A value the reader did not take in time is overwritten.
#include <atomic>
#include <cstdint>
#include <optional>
#include <utility>

namespace persona::runtime {

template <class T>
class LatestValue {
 public:
  // Writer thread only.
  void publish(T value) {
    slots_[write_] = std::move(value);
    // Hand the written slot over as the fresh one and take back whatever the reader left there.
    const std::uint32_t old = shared_.exchange(write_ | kFresh, std::memory_order_acq_rel);
    write_ = old & kIndex;
  }

  // Reader thread only: the newest value published since the last call, or nothing when none is new.
  std::optional<T> take() {
    if (!(shared_.load(std::memory_order_relaxed) & kFresh)) return std::nullopt;
    const std::uint32_t old = shared_.exchange(read_, std::memory_order_acq_rel);
    read_ = old & kIndex;
    return slots_[read_];
  }

 private:
  static constexpr std::uint32_t kFresh = 4;
  static constexpr std::uint32_t kIndex = 3;
  T slots_[3]{};
  std::uint32_t write_ = 0;            // the writer's slot
  std::uint32_t read_ = 1;             // the reader's slot
  std::atomic<std::uint32_t> shared_{2};  // the slot between them, and whether it holds a fresh value
};

}  // namespace persona::runtime
