// The MLLR estimate on data with a known transform, the model's Gaussians read from the installed
// files (and broken copies of them), and speaker profiles on disk. No decoding: also run under the
// sanitizers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "adaptation.h"
#include "persona/tracker/speech.h"
#include "support/test_env.h"

namespace persona {
namespace {
namespace fs = std::filesystem;

// The numbers of an MLLR text: n_class, n_streams, then per stream its length, A, b and h.
struct Transform {
  std::vector<std::vector<double>> a, b, h;  // per stream: A row-major, b, h
};
Transform parse(const std::string& text) {
  std::istringstream in(text);
  int n_class = 0, n_streams = 0;
  in >> n_class >> n_streams;
  EXPECT_EQ(n_class, 1);
  Transform t;
  for (int s = 0; s < n_streams; ++s) {
    int n = 0;
    in >> n;
    std::vector<double> a(static_cast<std::size_t>(n * n)), b(static_cast<std::size_t>(n)), h(static_cast<std::size_t>(n));
    for (auto& v : a) in >> v;
    for (auto& v : b) in >> v;
    for (auto& v : h) in >> v;
    t.a.push_back(a);
    t.b.push_back(b);
    t.h.push_back(h);
  }
  EXPECT_FALSE(in.fail());
  return t;
}

// Two codebooks of well-separated Gaussians in one 2-d stream; frames drawn from the Gaussians
// after a known affine map of their means (and a known variance scale) must give that map back.
TEST(Mllr, RecoversAKnownTransform) {
  speech::GaussianCodebooks g;
  g.n_codebooks = 2;
  g.n_streams = 1;
  g.n_densities = 4;
  g.stream_dims = {2};
  g.stream_offset = {0};
  g.dims = 2;
  // Far apart (unit variances) so that the posteriors under the unadapted means are unambiguous.
  const double means[2][4][2] = {{{0, 0}, {30, 0}, {0, 30}, {30, 30}}, {{-30, -30}, {-60, 0}, {15, -45}, {60, 60}}};
  for (int c = 0; c < 2; ++c)
    for (int d = 0; d < 4; ++d)
      for (int k = 0; k < 2; ++k) {
        g.mean.push_back(static_cast<float>(means[c][d][k]));
        g.var.push_back(1.0f);
      }
  const double A[2][2] = {{1.1, 0.2}, {-0.1, 0.9}}, b[2] = {0.5, -1.0}, scale = 1.5;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, std::sqrt(scale));
  speech::MllrEstimator est(g);
  for (int i = 0; i < 4000; ++i) {
    const int c = i % 2, d = (i / 2) % 4;
    float o[2];
    for (int r = 0; r < 2; ++r)
      o[r] = static_cast<float>(A[r][0] * means[c][d][0] + A[r][1] * means[c][d][1] + b[r] + noise(rng));
    est.add_frame(o, c);
  }
  est.add_frame(nullptr, 7);  // a codebook the model lacks: ignored
  EXPECT_EQ(est.frames(), 4000);
  const Transform t = parse(est.solve(0.0, true));
  ASSERT_EQ(t.a.size(), 1u);
  for (int r = 0; r < 2; ++r) {
    for (int k = 0; k < 2; ++k) EXPECT_NEAR(t.a[0][static_cast<std::size_t>(r * 2 + k)], A[r][k], 0.01) << r << k;
    EXPECT_NEAR(t.b[0][static_cast<std::size_t>(r)], b[r], 0.1) << r;
    EXPECT_NEAR(t.h[0][static_cast<std::size_t>(r)], scale, 0.1) << r;
  }
  // The prior pulls a transform learned from little data towards the identity.
  const Transform shrunk = parse(est.solve(4000.0 * 9, true));
  EXPECT_NEAR(shrunk.a[0][0], 1.0 + 0.1 * 0.1, 0.01);
  EXPECT_NEAR(shrunk.a[0][1], 0.2 * 0.1, 0.01);
  const Transform id = parse(speech::MllrEstimator::identity(g));
  EXPECT_EQ(id.a[0], (std::vector<double>{1, 0, 0, 1}));
  EXPECT_EQ(id.b[0], (std::vector<double>{0, 0}));
  EXPECT_EQ(id.h[0], (std::vector<double>{1, 1}));
}

TEST(Mllr, ReadsTheInstalledModelAndRejectsBrokenFiles) {
  const fs::path hmm = default_model_dir() / "en-us";
  auto g = speech::GaussianCodebooks::load(hmm / "means", hmm / "variances", 1e-4f);
  ASSERT_TRUE(g) << g.error().describe();
  EXPECT_EQ(g->n_codebooks, 42);  // PTM: one codebook per base phone
  EXPECT_EQ(g->n_streams, 3);
  EXPECT_EQ(g->n_densities, 128);
  EXPECT_EQ(g->stream_dims, (std::vector<int>{13, 13, 13}));
  EXPECT_EQ(g->mean.size(), 42u * 128u * 39u);
  EXPECT_GE(*std::min_element(g->var.begin(), g->var.end()), 1e-4f);

  const test::TempDir tmp;
  const fs::path& dir = tmp.path();
  std::string bytes(fs::file_size(hmm / "means"), '\0');
  std::ifstream(hmm / "means", std::ios::binary).read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  auto write = [&](const std::string& name, const std::string& content) {
    std::ofstream(dir / name, std::ios::binary) << content;
    return dir / name;
  };
  const fs::path truncated = write("truncated", bytes.substr(0, bytes.size() / 2));
  const fs::path text = write("text", "not a model\n");
  std::string flipped = bytes;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x55);
  const fs::path corrupt = write("corrupt", flipped);
  for (const fs::path& bad : {truncated, text, corrupt, dir / "missing"}) {
    auto r = speech::GaussianCodebooks::load(bad, hmm / "variances", 1e-4f);
    ASSERT_FALSE(r) << bad;
    EXPECT_NE(r.error().describe().find(bad.string()), std::string::npos) << r.error().describe();
  }
}

TEST(Speaker, ProfilesRoundTripThroughFilesAndBadFilesAreErrors) {
  const test::TempDir tmp;
  const fs::path& dir = tmp.path();
  const SpeakerProfile p{"1\n1\n1\n2 \n0.5 \n1 \n", 321, 4};
  ASSERT_TRUE(save_speaker_profile(p, dir / "p.json"));
  auto back = load_speaker_profile(dir / "p.json");
  ASSERT_TRUE(back) << back.error().describe();
  EXPECT_EQ(back->transform, p.transform);
  EXPECT_EQ(back->frames, p.frames);
  EXPECT_EQ(back->lines, p.lines);
  const std::pair<const char*, const char*> bad[] = {
      {"text.json", "not json"},
      {"array.json", "[1, 2]"},
      {"format.json", R"({"format": "other", "version": 1, "lines": 1, "frames": 1, "mllr": "x"})"},
      {"version.json", R"({"format": "persona-speaker-profile", "version": 2, "lines": 1, "frames": 1, "mllr": "x"})"},
      {"nomllr.json", R"({"format": "persona-speaker-profile", "version": 1, "lines": 1, "frames": 1})"},
      {"lines.json", R"({"format": "persona-speaker-profile", "version": 1, "lines": -1, "frames": 1, "mllr": "x"})"},
  };
  for (const auto& [name, content] : bad) {
    std::ofstream(dir / name) << content;
    auto r = load_speaker_profile(dir / name);
    ASSERT_FALSE(r) << name;
    EXPECT_EQ(r.error().code, ErrorCode::invalid_data) << name;
    EXPECT_EQ(r.error().where, (dir / name).string());
  }
  auto missing = load_speaker_profile(dir / "missing.json");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::not_found);
}

}  // namespace
}  // namespace persona
