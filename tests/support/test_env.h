#pragma once
// What every test needs of its surroundings: a temporary folder of its own, and the packaged files it
// depends on. Header-only; every test has tests/ on its include path.
#include <gtest/gtest.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>

namespace persona::test {

// A folder only this test (in this process) writes to, removed with everything in it when the
// object goes; concurrent runs of the same test never share one. PERSONA_KEEP_TEST_FILES=1 keeps it
// (its path is printed) for a look after a failure.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "persona_";
    if (info) name += std::string(info->test_suite_name()) + "." + info->name();
    for (char& c : name)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_') c = '_';
    std::string pattern = (std::filesystem::temp_directory_path() / (name + "_XXXXXX")).string();
    if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot create a temporary folder like " + pattern);
    path_ = pattern;
  }
  ~TempDir() {
    if (const char* keep = std::getenv("PERSONA_KEEP_TEST_FILES"); keep && std::string(keep) == "1") {
      std::cerr << "test files kept in " << path_ << "\n";
      return;
    }
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// The running test's own TempDir, made on first use and removed when the test process ends (CTest
// runs every test case in a process of its own).
inline const std::filesystem::path& test_temp_dir() {
  static std::map<std::string, std::unique_ptr<TempDir>> dirs;
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string key = info ? std::string(info->test_suite_name()) + "." + info->name() : std::string();
  auto& d = dirs[key];
  if (!d) d = std::make_unique<TempDir>();
  return d->path();
}

// A file or folder that a package of scripts/packages.txt installs. The test scripts install every
// one of them, so its absence is a broken set-up and fails the test (ASSERT_TRUE(installed(...)))
// instead of skipping it; only ../shared/data may be absent.
inline ::testing::AssertionResult installed(const std::filesystem::path& p, const char* package) {
  std::error_code ec;
  if (std::filesystem::exists(p, ec)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << p.string() << " is missing: install the Debian package " << package
                                       << " (scripts/setup.sh installs everything in scripts/packages.txt)";
}

}  // namespace persona::test
