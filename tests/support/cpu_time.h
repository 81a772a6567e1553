#pragma once
// Timing for the speed smoke tests (the *Speed* tests): process CPU time, every thread counted, so
// a path that works on several threads is charged for all of them. Header-only.
#include <algorithm>
#include <ctime>
#include <functional>
#include <vector>

namespace persona::test {

// Median process CPU seconds of `runs` calls of `f`, after one warm-up call.
inline double median_cpu_s(const std::function<void()>& f, int runs) {
  f();
  std::vector<double> t;
  for (int i = 0; i < std::max(1, runs); ++i) {
    const std::clock_t c0 = std::clock();
    f();
    t.push_back(double(std::clock() - c0) / CLOCKS_PER_SEC);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace persona::test
