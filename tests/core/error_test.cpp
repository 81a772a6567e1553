#include <gtest/gtest.h>

#include "persona/core/error.h"
#include "persona/core/log.h"

namespace persona {
namespace {

TEST(Error, CaptureTurnsExceptionsIntoResults) {
  Result<int> r = capture([]() -> int { fail(ErrorCode::invalid_data, "bad accessor", "box.gltf"); });
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::invalid_data);
  EXPECT_EQ(r.error().describe(), "box.gltf: bad accessor");
  Result<int> good = capture([] { return 7; });
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(good.value(), 7);
  Result<void> v = capture([] {});
  EXPECT_TRUE(v.ok());
}

TEST(Log, SinkReceivesMessages) {
  std::vector<std::string> got;
  set_log_sink([&](LogLevel, std::string_view m) { got.emplace_back(m); });
  log::warn("weights for {} missing targets ignored", 3);
  set_log_sink(nullptr);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], "weights for 3 missing targets ignored");
}

}  // namespace
}  // namespace persona
