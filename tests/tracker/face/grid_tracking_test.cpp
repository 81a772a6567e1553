// Real video: the GRID clips of ../shared/data/grid-dev (360x288, 25 fps, 3 s; skipped when absent),
// each tracked with its own audio track and transcript in the three modes through face::Tracker, as
// `persona track --video CLIP.mpg --text "..."` does. No truth here: what is checked is that every
// frame has a face, that the rigid landmarks hold still (jitter), and that the jaw the video sees
// follows the jaw the speech implies (jawOpen correlation video ~ audio).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <string>
#include <vector>

#include "persona/assets/face_model.h"
#include "persona/core/blendshapes.h"
#include "persona/tracker/audio.h"
#include "persona/tracker/phoneme_map.h"
#include "persona/tracker/speech.h"
#include "persona/tracker/tracker.h"
#include "persona/tracker/video.h"
#include "support/test_env.h"

namespace persona {
namespace {

namespace fs = std::filesystem;

const fs::path kDir = fs::path(PERSONA_SHARED_DATA_DIR) / "grid-dev";

// Bounds from the figures this test measures (docs/closed_loop.md): rigid jitter 0.88-1.53% of the
// eye-corner distance, jawOpen correlation video~audio 0.445-0.724 (0.559-0.739 since the head's new
// mouth and the closure weight; the bound stays). Margins: the worst jitter plus a fifth, the lowest
// correlation less 0.085. No first frame is warned about as not neutral.
constexpr double kMaxJitter = 0.0184;
constexpr double kMinJawCorrelation = 0.36;

struct ClipTrack {
  std::size_t frames = 0, with_face = 0;
  std::vector<Landmarks68> landmarks;  // the detector's, per frame with a face
  std::vector<double> jaw;             // jawOpen per frame
};

// One clip in one mode (targets null: video mode; detector null: audio mode).
ClipTrack track(const fs::path& video, const FaceModel& model, bool with_landmarks, const face::PhonemeTargets* targets) {
  ClipTrack out;
  auto source = open_video_file(video);
  EXPECT_TRUE(source.ok()) << source.error().describe();
  if (!source.ok()) return out;
  std::unique_ptr<LandmarkDetector> detector;
  if (with_landmarks) {
    auto d = make_dlib_landmark_detector();
    EXPECT_TRUE(d.ok()) << d.error().describe();
    if (!d.ok()) return out;
    detector = std::move(*d);
  }
  auto tracker = face::Tracker::create(model, std::move(detector), (*source)->width(), (*source)->height());
  EXPECT_TRUE(tracker.ok()) << tracker.error().describe();
  if (!tracker.ok()) return out;
  for (;;) {
    auto next = (*source)->next();
    EXPECT_TRUE(next.ok()) << next.error().describe();
    if (!next.ok() || !next->has_value()) break;
    const auto target = targets ? targets->at((*next)->time_s) : std::nullopt;
    auto tracked = tracker->track(**next, target ? &*target : nullptr);
    EXPECT_TRUE(tracked.ok()) << tracked.error().describe();
    if (!tracked.ok()) break;
    ++out.frames;
    if (tracked->landmarks.has_face()) {
      ++out.with_face;
      out.landmarks.push_back(tracked->landmarks.points);
    }
    out.jaw.push_back(tracked->face ? tracked->face->unit(Unit::jawOpen) : 0.0);
  }
  if (with_landmarks) {
    EXPECT_TRUE(tracker->neutral_check().has_value());
    if (const auto& check = tracker->neutral_check()) {
      EXPECT_TRUE(check->neutral) << video.filename() << ": " << check->unit << " " << check->largest;
    }
  }
  return out;
}

// Mean length of the second difference of the rigid points (nose bridge 27-30, eye corners 36 39 42
// 45) over the outer-eye-corner distance: what a still head's landmarks shake by.
double rigid_jitter(const std::vector<Landmarks68>& seq) {
  const int rigid[] = {27, 28, 29, 30, 36, 39, 42, 45};
  double sum = 0;
  int n = 0;
  for (std::size_t t = 1; t + 1 < seq.size(); ++t) {
    const double eyes = glm::length(seq[t][45] - seq[t][36]);
    for (int k : rigid) {
      sum += double(glm::length(seq[t + 1][k] - 2.0f * seq[t][k] + seq[t - 1][k])) / eyes;
      ++n;
    }
  }
  return n ? sum / n : 0.0;
}

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = std::min(a.size(), b.size());
  const double ma = std::accumulate(a.begin(), a.begin() + std::ptrdiff_t(n), 0.0) / double(n);
  const double mb = std::accumulate(b.begin(), b.begin() + std::ptrdiff_t(n), 0.0) / double(n);
  double ab = 0, aa = 0, bb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    ab += (a[i] - ma) * (b[i] - mb);
    aa += (a[i] - ma) * (a[i] - ma);
    bb += (b[i] - mb) * (b[i] - mb);
  }
  return ab / std::sqrt(aa * bb);
}

// Every clip: a face in every frame (joint mode), jitter and correlation within the bounds above.
TEST(GridTracking, EveryFrameHasAFaceStillLandmarksAndTheJawFollowsTheSpeech) {
  if (!fs::exists(kDir / "transcripts.tsv")) GTEST_SKIP() << "no " << kDir << " (shared evaluation data)";
  ASSERT_TRUE(test::installed(PERSONA_DLIB_LANDMARK_MODEL, "libdlib-data"));
  auto model = load_face_model(std::string(PERSONA_ASSETS_BUILD_DIR) + "/face_model.bin");
  ASSERT_TRUE(model.ok()) << model.error().describe();
  auto map = animation::load_phoneme_map(std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json");
  ASSERT_TRUE(map.ok());
  auto engine = SpeechEngine::create();
  ASSERT_TRUE(engine.ok()) << engine.error().describe();
  std::ifstream tsv(kDir / "transcripts.tsv");
  std::string line;
  int clips = 0;
  while (std::getline(tsv, line)) {
    const auto tab = line.find('\t');
    if (tab == std::string::npos) continue;
    const std::string id = line.substr(0, tab), text = line.substr(tab + 1);
    const fs::path video = kDir / (id + ".mpg");
    if (!fs::exists(video)) continue;
    SCOPED_TRACE(id);
    auto audio = load_video_audio(video);
    ASSERT_TRUE(audio.ok()) << audio.error().describe();
    AlignReport report;
    auto alignment = engine->align_transcript(*audio, text, &report);
    ASSERT_TRUE(alignment.ok()) << alignment.error().describe();
    EXPECT_FALSE(report.used_recognition) << "the transcript did not align";
    auto targets = face::PhonemeTargets::create(*alignment, *map, audio->duration());
    ASSERT_TRUE(targets.ok());
    const ClipTrack joint = track(video, *model, true, &*targets);
    const ClipTrack video_only = track(video, *model, true, nullptr);
    const ClipTrack audio_only = track(video, *model, false, &*targets);
    ASSERT_EQ(joint.frames, video_only.frames);
    ASSERT_EQ(joint.frames, audio_only.frames);
    const double jitter = rigid_jitter(video_only.landmarks);
    const double corr_video = correlation(video_only.jaw, audio_only.jaw);
    const double corr_joint = correlation(joint.jaw, audio_only.jaw);
    std::printf("%s: %zu frames, %zu with a face (joint), rigid jitter %.2f%%, jawOpen corr. video~audio %.3f, "
                "joint~audio %.3f; audio %.3f s\n", id.c_str(), joint.frames, joint.with_face, 100.0 * jitter,
                corr_video, corr_joint, audio->duration());
    EXPECT_EQ(joint.with_face, joint.frames);
    EXPECT_LT(jitter, kMaxJitter);
    EXPECT_GT(corr_video, kMinJawCorrelation);
    ++clips;
  }
  EXPECT_GT(clips, 0) << "no clips listed in " << (kDir / "transcripts.tsv");
}

}  // namespace
}  // namespace persona
