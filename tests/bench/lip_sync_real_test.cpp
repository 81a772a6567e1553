// The audio path's mouth against real talking faces: the GRID clips of ../shared/data/grid-dev
// (skipped when absent). The avatar's inner-lip opening from each clip's audio and script must follow
// the real one (dlib's) better than the audio's loudness does, as issue 11 asks: mean Pearson r at
// lag 0 of at least 0.55, and at least 0.1 above the loudness baseline's (docs/lip_sync.md: measured
// 0.580 against 0.403).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "persona/tracker/landmarks.h"
#include "real_faces.h"
#include "support/test_env.h"

namespace persona {
namespace {

namespace fs = std::filesystem;

TEST(LipSyncReal, TheAvatarsMouthFollowsRealFacesBetterThanLoudness) {
  const fs::path dir = fs::path(PERSONA_SHARED_DATA_DIR) / "grid-dev";
  if (!fs::exists(dir / "transcripts.tsv")) GTEST_SKIP() << "no " << dir << " (shared evaluation data)";
  ASSERT_TRUE(test::installed(PERSONA_DLIB_LANDMARK_MODEL, "libdlib-data"));
  auto clips = bench::read_clip_list(dir / "transcripts.tsv");
  ASSERT_TRUE(clips.ok()) << clips.error().describe();
  auto gauge = bench::MouthGauge::load(std::string(PERSONA_ASSETS_BUILD_DIR) + "/reference_head.glb");
  auto map = animation::load_phoneme_map(std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json");
  auto speech = SpeechEngine::create();
  auto detector = make_dlib_landmark_detector();
  ASSERT_TRUE(gauge.ok() && map.ok() && speech.ok() && detector.ok());
  bench::RealClipSetup setup;
  setup.speech = &*speech;
  setup.detector = detector->get();
  setup.gauge = &*gauge;
  setup.map = &*map;
  double loudness = 0, phones = 0, energy = 0;
  for (const auto& [id, script] : *clips) {
    auto c = bench::measure_real_clip(dir / (id + ".mpg"), script, setup);
    ASSERT_TRUE(c.ok()) << id << ": " << c.error().describe();
    const double r[3] = {bench::pearson(c->real, c->loudness), bench::pearson(c->real, c->phones_only),
                         bench::pearson(c->real, c->energy)};
    std::printf("%s: r loudness %.3f, phones only %.3f, with the voice's energy %.3f\n", id.c_str(), r[0], r[1], r[2]);
    loudness += r[0];
    phones += r[1];
    energy += r[2];
  }
  const auto n = double(clips->size());
  ASSERT_GE(n, 3);
  std::printf("mean: loudness %.3f, phones only %.3f, with energy %.3f\n", loudness / n, phones / n, energy / n);
  EXPECT_GE(energy / n, 0.55);
  EXPECT_GE(energy / n, loudness / n + 0.1);
  EXPECT_GE(energy, phones) << "the voice's energy must not cost correlation";
}

}  // namespace
}  // namespace persona
