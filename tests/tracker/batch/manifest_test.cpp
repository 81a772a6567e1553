// Manifests and shards (batch.h): every kind of bad line is kept and says why; shards partition a
// manifest, balance it by duration and do not depend on its order.
#include <algorithm>
#include <fstream>
#include <numeric>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "persona/tracker/batch.h"
#include "support/test_env.h"

namespace persona::batch {
namespace {

TEST(Manifest, ReadsLinesAndResolvesPaths) {
  const std::string text =
      "\xEF\xBB\xBF# a comment\r\n"
      "a.wav\tHello there.\r\n"
      "\n"
      "sub/b.flac\tGood night.\tline_b\n"
      "/abs/c.wav\tThird line\n";
  auto m = parse_manifest(text, "/data/lines.tsv");
  ASSERT_TRUE(m.ok()) << m.error().describe();
  ASSERT_EQ(m->lines.size(), 3u);
  EXPECT_EQ(m->lines[0].line, 2u);
  EXPECT_EQ(m->lines[0].audio, std::filesystem::path("/data/a.wav"));
  EXPECT_EQ(m->lines[0].script, "Hello there.");
  EXPECT_EQ(m->lines[0].id, "a");
  EXPECT_EQ(m->lines[1].line, 4u);
  EXPECT_EQ(m->lines[1].audio, std::filesystem::path("/data/sub/b.flac"));
  EXPECT_EQ(m->lines[1].id, "line_b");
  EXPECT_EQ(m->lines[2].audio, std::filesystem::path("/abs/c.wav"));
  for (const auto& l : m->lines) EXPECT_TRUE(l.problem.empty()) << l.line << ": " << l.problem;
}

TEST(Manifest, BadLinesAreKeptWithTheirProblem) {
  const std::string text =
      "a.wav\tone\n"
      "b.wav\ttwo\ta\n"              // the id of line 1
      "c.wav\tthree\tc\textra\n"     // too many fields
      "\tno audio\n"
      "d.wav\t\xC3\x28 broken\n"     // not UTF-8
      "e.wav\tfine\t..\n"            // an id that cannot name a file
      "f.wav\n";                     // no script: kept without a problem (recognize mode needs none)
  auto m = parse_manifest(text, "m.tsv");
  ASSERT_TRUE(m.ok());
  ASSERT_EQ(m->lines.size(), 7u);
  EXPECT_TRUE(m->lines[0].problem.empty());
  EXPECT_NE(m->lines[1].problem.find("already used on line 1"), std::string::npos) << m->lines[1].problem;
  EXPECT_NE(m->lines[2].problem.find("4 tab-separated fields"), std::string::npos) << m->lines[2].problem;
  EXPECT_NE(m->lines[3].problem.find("no audio"), std::string::npos) << m->lines[3].problem;
  EXPECT_NE(m->lines[4].problem.find("UTF-8"), std::string::npos) << m->lines[4].problem;
  EXPECT_NE(m->lines[5].problem.find("cannot name a file"), std::string::npos) << m->lines[5].problem;
  EXPECT_TRUE(m->lines[6].problem.empty());
  EXPECT_TRUE(m->lines[6].script.empty());
}

TEST(Manifest, FileErrors) {
  EXPECT_EQ(read_manifest("/nonexistent/lines.tsv").error().code, ErrorCode::not_found);
  const test::TempDir tmp;
  EXPECT_EQ(read_manifest(tmp.path()).error().code, ErrorCode::invalid_argument);
  {
    std::ofstream(tmp / "empty.tsv") << "# only a comment\n\n";
    std::ofstream binary(tmp / "binary.tsv", std::ios::binary);
    binary.write("RIFF\0\0\0\0WAVE", 12);
  }
  EXPECT_EQ(read_manifest(tmp / "empty.tsv").error().code, ErrorCode::invalid_data);
  EXPECT_EQ(read_manifest(tmp / "binary.tsv").error().code, ErrorCode::invalid_data);
}

TEST(Shard, ParsesKOfN) {
  auto s = parse_shard("3/4");
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->index, 3u);
  EXPECT_EQ(s->count, 4u);
  for (const char* bad : {"0/4", "5/4", "1/0", "a/b", "1/2/3", "2", "", "-1/2", "1/2x"})
    EXPECT_FALSE(parse_shard(bad).ok()) << bad;
}

// 101 lines of 1-6 s across 4 shards: every line in exactly one shard; the loads within the longest
// line of each other; the same ids per shard after shuffling the manifest.
TEST(Shard, PartitionsBalancesAndIgnoresOrder) {
  std::vector<ManifestLine> lines;
  std::vector<double> durations;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> seconds(1.0, 6.0);
  for (int i = 0; i < 101; ++i) {
    ManifestLine l;
    l.line = std::size_t(i + 1);
    l.id = "line" + std::to_string(i);
    l.audio = l.id + ".wav";
    lines.push_back(l);
    durations.push_back(seconds(rng));
  }
  auto ids_of = [](const std::vector<ManifestLine>& ls, const std::vector<std::size_t>& part) {
    std::set<std::string> ids;
    for (std::size_t i : part) ids.insert(ls[i].id);
    return ids;
  };
  std::vector<std::set<std::string>> parts;
  std::vector<double> loads;
  std::set<std::size_t> seen;
  for (std::size_t k = 1; k <= 4; ++k) {
    const auto part = shard_lines(lines, durations, Shard{k, 4});
    double load = 0;
    for (std::size_t i : part) {
      EXPECT_TRUE(seen.insert(i).second) << "line " << i << " in two shards";
      load += durations[i];
    }
    loads.push_back(load);
    parts.push_back(ids_of(lines, part));
  }
  EXPECT_EQ(seen.size(), lines.size());
  const double longest = *std::max_element(durations.begin(), durations.end());
  EXPECT_LE(*std::max_element(loads.begin(), loads.end()) - *std::min_element(loads.begin(), loads.end()), longest);
  std::printf("shard loads: %.1f %.1f %.1f %.1f s\n", loads[0], loads[1], loads[2], loads[3]);

  std::vector<std::size_t> order(lines.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<ManifestLine> shuffled;
  std::vector<double> shuffled_durations;
  for (std::size_t i : order) {
    shuffled.push_back(lines[i]);
    shuffled_durations.push_back(durations[i]);
  }
  for (std::size_t k = 1; k <= 4; ++k)
    EXPECT_EQ(ids_of(shuffled, shard_lines(shuffled, shuffled_durations, Shard{k, 4})), parts[k - 1]) << "shard " << k;
}

}  // namespace
}  // namespace persona::batch
