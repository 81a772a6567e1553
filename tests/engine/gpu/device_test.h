#pragma once
// Fixture for every test that needs a Vulkan device: creates an Engine on its own device (lavapipe
// under CTest, validation on via PERSONA_VALIDATION=1) and fails the test if the validation layer
// reported any warning or error, including at teardown.
#include <atomic>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "persona/core/log.h"
#include "persona/engine/engine.h"

namespace persona::test {

class DeviceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    validation_messages_ = 0;
    // Validation messages reach the log as "vulkan validation: ..." (engine/gpu/context.cpp);
    // counting them here also catches those sent while the device is destroyed.
    set_log_sink([this](LogLevel level, std::string_view msg) {
      if (msg.find("vulkan validation:") != std::string_view::npos && level >= LogLevel::warn) ++validation_messages_;
      if (level >= LogLevel::info) std::cerr << msg << "\n";
    });
    auto e = Engine::create();
    ASSERT_TRUE(e.ok()) << e.error().describe();
    engine = std::move(e.value());
  }

  void TearDown() override {
    if (engine) {
      const ValidationCounts c = engine->validation_counts();
      EXPECT_EQ(c.total(), 0u) << c.errors << " validation errors, " << c.warnings << " warnings";
    }
    engine.reset();
    set_log_sink(nullptr);
    EXPECT_EQ(validation_messages_.load(), 0) << "validation messages (see the log above)";
  }

  std::unique_ptr<Engine> engine;

 private:
  std::atomic<int> validation_messages_{0};
};

// The seed for random test inputs: PERSONA_TEST_SEED when set, else a fresh one; always printed.
inline unsigned test_seed() {
  static const unsigned seed = [] {
    const char* s = std::getenv("PERSONA_TEST_SEED");
    unsigned v = s ? static_cast<unsigned>(std::strtoul(s, nullptr, 10)) : std::random_device{}();
    std::cerr << "random inputs: seed " << v << " (rerun with PERSONA_TEST_SEED=" << v << ")\n";
    return v;
  }();
  return seed;
}

}  // namespace persona::test
