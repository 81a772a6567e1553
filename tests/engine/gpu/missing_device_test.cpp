// No usable Vulkan driver: Engine::create returns a clear Error instead of crashing. Runs in its
// own process because it points the loader at a driver manifest that does not exist.
#include <cstdlib>

#include <gtest/gtest.h>

#include "persona/engine/engine.h"

namespace persona {
namespace {

TEST(MissingDevice, CreateReturnsDeviceError) {
  ::setenv("VK_ICD_FILENAMES", "/nonexistent/persona_no_driver_icd.json", 1);
  ::unsetenv("VK_DRIVER_FILES");
  EngineConfig c;
  c.validation = false;
  auto e = Engine::create(c);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().code, ErrorCode::device);
  EXPECT_FALSE(e.error().message.empty());
  std::cerr << "error as reported: " << e.error().describe() << "\n";
  EXPECT_NE(e.error().message.find("driver"), std::string::npos) << e.error().message;
}

}  // namespace
}  // namespace persona
