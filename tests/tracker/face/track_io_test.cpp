// `persona track`'s inputs and outputs on a short video made here: frames of the reference head rendered
// by the engine (lavapipe) with the jaw moving, muxed by ffmpeg with a flite utterance. The video's
// own audio track drives joint mode exactly as the same audio given with --audio; CSV output; the ARKit
// CSV and glTF exports; the --render-out video; audio shorter or longer than the video. The dlib model,
// ffmpeg and a Vulkan device are required: their absence fails.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "persona/assets/face_model.h"
#include "persona/core/blendshapes.h"
#include "persona/engine/deform.h"
#include "persona/engine/gltf_export.h"
#include "persona/engine/gltf_loader.h"
#include "persona/tracker/animation_io.h"
#include "persona/tracker/audio.h"
#include "persona/tracker/phoneme_map.h"
#include "persona/tracker/synth.h"
#include "persona/tracker/tracker.h"
#include "persona/tracker/video.h"
#include "support/reference_head_scene.h"
#include "support/test_env.h"

namespace persona {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 20;  // 0.8 s at 25 fps
const char* kScript = "Bob made a map of the moon.";

int run(const std::string& cmd) { return std::system(cmd.c_str()); }

std::string quoted(const fs::path& p) { return "\"" + p.string() + "\""; }

// A command's stdout and its wait status (-1 when it does not start).
struct Ran {
  int status = -1;
  std::string out;
};
Ran run_capturing(const std::string& cmd) {
  Ran r;
  if (std::FILE* pipe = popen(cmd.c_str(), "r")) {
    char buf[4096];
    while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) r.out.append(buf, n);
    r.status = pclose(pipe);
  }
  return r;
}

// Output of a command (stdout), or empty when it fails.
std::string output_of(const std::string& cmd) {
  Ran r = run_capturing(cmd);
  return r.status == 0 ? r.out : std::string();
}

// The renders (made once per test process, in process: tests/support/reference_head_scene.h) and the
// utterance: frame 0 neutral, then the jaw opening and closing; speech.wav is 1.7 s, longer than the
// 0.8 s of frames.
struct Clip {
  fs::path dir, speech, video;  // video: the frames with speech.wav as its audio track (AAC)
  synth::SynthUtterance utterance;
  std::string error;
};

const Clip& clip() {
  static const test::TempDir tmp;
  static Clip c = [] {
    Clip x;
    x.dir = tmp.path();
    auto u = synth::synthesize(kScript, "slt");
    if (!u) return x.error = u.error().describe(), x;
    x.utterance = *u;
    x.speech = x.dir / "speech.wav";
    if (!save_wav(x.speech, u->samples, u->sample_rate)) return x.error = "cannot write speech.wav", x;
    if (!test::reference_head_scene().error.empty()) return x.error = test::reference_head_scene().error, x;
    // The frames as one raw RGBA stream for ffmpeg.
    const fs::path raw = x.dir / "frames.rgba";
    std::ofstream out(raw, std::ios::binary);
    for (int i = 0; i < kFrames; ++i) {
      const float jaw = i == 0 ? 0.0f : float(0.3 * (1.0 - std::cos(2.0 * 3.14159265 * i / 10.0)));
      AvatarPose pose;
      const RenderedImage image = test::render_reference_head(pose, {{"jawOpen", jaw}}, 0.0f, 0.0f);
      if (image.width != 640 || image.height != 480) return x.error = "a render failed", x;
      out.write(reinterpret_cast<const char*>(image.rgba8.data()), std::streamsize(image.rgba8.size()));
    }
    out.close();
    if (!out) return x.error = "cannot write the frames", x;
    x.video = x.dir / "clip.mp4";
    const std::string mux = "ffmpeg -nostdin -hide_banner -loglevel error -y -f rawvideo -pix_fmt rgba -s 640x480 "
                            "-framerate 25 -i " + quoted(raw) + " -i " + quoted(x.speech) +
                            " -map 0:v -map 1:a -c:v libx264 -pix_fmt yuv420p -crf 12 -c:a aac " + quoted(x.video);
    if (run(mux) != 0) return x.error = "failed: " + mux, x;
    return x;
  }();
  return c;
}

// `persona track --video VIDEO ARGS --out OUT`, the renders' camera (30 degrees vertical at 4:3).
nlohmann::json track(const fs::path& video, const std::string& args, const fs::path& out) {
  const std::string cmd = std::string("\"") + PERSONA_CLI + "\" --log-level warn track --video " + quoted(video) +
                          " --fov 39.2 " + args + " --out " + quoted(out);
  EXPECT_EQ(run(cmd), 0) << cmd;
  if (out.extension() != ".json") return {};
  std::ifstream in(out);
  return nlohmann::json::parse(in, nullptr, false);
}

#define REQUIRE_CLIP()                                                            \
  ASSERT_FALSE(std::string(PERSONA_CLI).empty()) << "the persona tool is not built"; \
  ASSERT_TRUE(test::installed(PERSONA_DLIB_LANDMARK_MODEL, "libdlib-data"));     \
  ASSERT_TRUE(clip().error.empty()) << clip().error

// The video's own track (no --audio) and the same track extracted to a float WAV by ffmpeg and given
// as --audio: the same joint track, number for number.
TEST(TrackIo, OwnAudioTrackEqualsTheSameAudioGiven) {
  REQUIRE_CLIP();
  const test::TempDir tmp;
  const fs::path extracted = tmp / "extracted.wav";
  ASSERT_EQ(run("ffmpeg -nostdin -hide_banner -loglevel error -y -i " + quoted(clip().video) +
                " -vn -c:a pcm_f32le " + quoted(extracted)), 0);
  const std::string text = std::string("--text \"") + kScript + "\"";
  const auto own = track(clip().video, text, tmp / "own.json");
  const auto given = track(clip().video, text + " --audio " + quoted(extracted), tmp / "given.json");
  ASSERT_FALSE(own.is_discarded() || given.is_discarded());
  EXPECT_EQ(own.at("mode"), "joint");
  EXPECT_EQ(given.at("mode"), "joint");
  ASSERT_EQ(own.at("frames").size(), std::size_t(kFrames));
  ASSERT_EQ(given.at("frames").size(), std::size_t(kFrames));
  for (std::size_t i = 0; i < std::size_t(kFrames); ++i) {
    EXPECT_TRUE(own["frames"][i].at("speech").get<bool>()) << "frame " << i;
    EXPECT_EQ(own["frames"][i].at("coefficients"), given["frames"][i].at("coefficients")) << "frame " << i;
    EXPECT_EQ(own["frames"][i].at("rotation"), given["frames"][i].at("rotation")) << "frame " << i;
  }
  // And the speech moved the face: joint is not video mode.
  const auto video = track(clip().video, "--mode video", tmp / "video.json");
  ASSERT_FALSE(video.is_discarded());
  EXPECT_NE(video["frames"][5].at("coefficients"), own["frames"][5].at("coefficients"));
}

// A video without an audio track: video mode with no --audio; an error when joint mode is asked for.
TEST(TrackIo, VideoWithoutAudioIsVideoModeOrAnError) {
  REQUIRE_CLIP();
  const test::TempDir tmp;
  const fs::path silent = tmp / "silent.mp4";
  ASSERT_EQ(run("ffmpeg -nostdin -hide_banner -loglevel error -y -i " + quoted(clip().video) + " -an -c:v copy " +
                quoted(silent)), 0);
  const auto j = track(silent, "", tmp / "t.json");
  ASSERT_FALSE(j.is_discarded());
  EXPECT_EQ(j.at("mode"), "video");
  EXPECT_EQ(j.at("frames").size(), std::size_t(kFrames));
  const std::string cmd = std::string("\"") + PERSONA_CLI + "\" --log-level off track --video " + quoted(silent) +
                          " --mode joint --out " + quoted(tmp / "joint.json");
  const int status = run(cmd);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1) << cmd;
}

// A video with no face in it (ffmpeg's test pattern): video mode has nothing to track, so the command
// fails (exit 1) saying so, and writes no output; audio mode does not look for one.
TEST(TrackIo, AVideoWithNoFaceIsAClearError) {
  const test::TempDir tmp;
  const fs::path pattern = tmp / "pattern.mp4";
  ASSERT_EQ(run("ffmpeg -nostdin -hide_banner -loglevel error -y -f lavfi -i testsrc=size=320x240:rate=25:duration=1 "
                "-c:v libx264 -pix_fmt yuv420p " + quoted(pattern)), 0);
  const fs::path out = tmp / "t.json";
  const std::string cmd = std::string("\"") + PERSONA_CLI + "\" track --video " + quoted(pattern) + " --out " +
                          quoted(out) + " 2>&1";
  const Ran ran = run_capturing(cmd);
  ASSERT_TRUE(WIFEXITED(ran.status)) << cmd;
  EXPECT_EQ(WEXITSTATUS(ran.status), 1) << ran.out;
  EXPECT_NE(ran.out.find("no face in any of the 25 frames"), std::string::npos) << ran.out;
  EXPECT_FALSE(fs::exists(out));
}

// CSV: the header names every column (pose, the 46 units by name, the 52 ARKit weights prefixed), one
// row per frame with as many cells, the same numbers as the JSON.
TEST(TrackIo, CsvHasAHeaderAndARowPerFrame) {
  REQUIRE_CLIP();
  const test::TempDir tmp;
  track(clip().video, "--mode video", tmp / "t.csv");
  const auto j = track(clip().video, "--mode video", tmp / "t.json");
  std::ifstream in(tmp / "t.csv");
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  auto split = [](const std::string& s) {
    std::vector<std::string> cells;
    std::stringstream ss(s);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    return cells;
  };
  const auto header = split(line);
  ASSERT_EQ(header.size(), 9 + kNumUnits + kNumArkit);
  EXPECT_EQ(header[0], "t");
  EXPECT_EQ(header[1], "confidence");
  EXPECT_EQ(header[2], "rot_w");
  EXPECT_EQ(header[8], "tz");
  for (std::size_t u = 0; u < kNumUnits; ++u) EXPECT_EQ(header[9 + u], unit_names()[u]);
  for (std::size_t a = 0; a < kNumArkit; ++a) EXPECT_EQ(header[9 + kNumUnits + a], "arkit_" + std::string(arkit_names()[a]));
  std::size_t rows = 0;
  const auto jaw = std::size_t(Unit::jawOpen);
  while (std::getline(in, line)) {
    const auto cells = split(line);
    ASSERT_EQ(cells.size(), header.size()) << "row " << rows;
    const auto& f = j["frames"][rows];
    EXPECT_NEAR(std::stod(cells[0]), f["t"].get<double>(), 1e-9);
    EXPECT_NEAR(std::stod(cells[9 + jaw]), f["coefficients"][jaw].get<double>(), 1e-6);
    EXPECT_NEAR(std::stod(cells[9 + kNumUnits]), f["arkit"][std::string(arkit_names()[0])].get<double>(), 1e-6);
    ++rows;
  }
  EXPECT_EQ(rows, std::size_t(kFrames));
}

// --format arkit-csv (explicit, whatever the extension) and a .glb by its extension carry the same
// frames as the JSON: ARKit CSV rows by Live Link Face name and the head angles of the pose; the glTF
// animation sampled at each frame's time gives its jawOpen and its head rotation (the reference head's
// head joint rests at the identity).
TEST(TrackIo, ArkitCsvAndGltfCarryTheTrack) {
  REQUIRE_CLIP();
  const test::TempDir tmp;
  const auto j = track(clip().video, "--mode video", tmp / "t.json");
  track(clip().video, "--mode video --format arkit-csv", tmp / "t.llf");
  track(clip().video, "--mode video", tmp / "t.glb");
  ASSERT_FALSE(j.is_discarded());
  ASSERT_EQ(j.at("frames").size(), std::size_t(kFrames));
  auto split = [](const std::string& s) {
    std::vector<std::string> cells;
    std::stringstream ss(s);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    return cells;
  };
  std::ifstream in(tmp / "t.llf");
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  const auto header = split(line);
  ASSERT_EQ(header.size(), 63u);
  const auto column = [&](const std::string& name) { return std::size_t(std::find(header.begin(), header.end(), name) - header.begin()); };
  const std::size_t jaw_col = column("JawOpen"), yaw_col = column("HeadYaw");
  ASSERT_LT(jaw_col, header.size());
  ASSERT_LT(yaw_col, header.size());
  std::size_t rows = 0;
  for (; std::getline(in, line); ++rows) {
    ASSERT_LT(rows, std::size_t(kFrames));
    const auto cells = split(line);
    const auto& f = j["frames"][rows];
    ASSERT_TRUE(f.contains("arkit")) << "frame " << rows;
    EXPECT_EQ(cells[0], animation::live_link_timecode(f["t"].get<double>(), 25.0));
    EXPECT_NEAR(std::stod(cells[jaw_col]), f["arkit"]["jawOpen"].get<double>(), 1e-6) << "frame " << rows;
    HeadPose pose;
    const auto wxyz = f["rotation"].get<std::array<float, 4>>();
    pose.rotation = {wxyz[1], wxyz[2], wxyz[3], wxyz[0]};
    EXPECT_NEAR(std::stod(cells[yaw_col]), animation::head_yaw_pitch_roll(pose)[0], 1e-5) << "frame " << rows;
  }
  EXPECT_EQ(rows, std::size_t(kFrames));

  auto glb = load_gltf(tmp / "t.glb");
  ASSERT_TRUE(glb.ok()) << glb.error().describe();
  const AvatarAsset& asset = **glb;
  int anim = -1;
  for (std::size_t a = 0; a < asset.animations.size(); ++a)
    if (asset.animations[a].name == kExportedAnimationName) anim = int(a);
  ASSERT_GE(anim, 0);
  const int head = head_node(asset);
  ASSERT_GE(head, 0);
  const auto& names = asset.meshes[0].target_names;
  const std::size_t jaw = std::size_t(std::find(names.begin(), names.end(), "jawOpen") - names.begin());
  ASSERT_LT(jaw, names.size());
  for (std::size_t i = 0; i < std::size_t(kFrames); ++i) {
    const auto& f = j["frames"][i];
    AvatarPose pose = AvatarPose::rest(asset);
    ASSERT_TRUE(sample_animation(asset, anim, f["t"].get<float>(), pose).ok());
    EXPECT_NEAR(pose.weights[0][jaw], f["arkit"]["jawOpen"].get<float>(), 1e-5f) << "frame " << i;
    const glm::quat q = pose.local[std::size_t(head)].rotation;
    const auto wxyz = f["rotation"].get<std::array<float, 4>>();
    // q and -q are the same rotation: the export keeps consecutive keys on one side.
    const float side = q.w * wxyz[0] + q.x * wxyz[1] + q.y * wxyz[2] + q.z * wxyz[3] < 0.0f ? -1.0f : 1.0f;
    const std::array<float, 4> got{q.w, q.x, q.y, q.z};
    for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(side * got[k], wxyz[k], 1e-5f) << "frame " << i << " component " << k;
  }
}

// --render-out: an H.264 video of the input (640x480) beside the avatar panel (480x480), every frame,
// with an audio stream as long as the frames.
TEST(TrackIo, RenderOutHasTheFramesBesideTheAvatarWithAudio) {
  REQUIRE_CLIP();
  const test::TempDir tmp;
  const fs::path mp4 = tmp / "view.mp4";
  track(clip().video, std::string("--text \"") + kScript + "\" --render-out " + quoted(mp4), tmp / "t.json");
  ASSERT_TRUE(fs::exists(mp4));
  const std::string probe = "ffprobe -v error -count_frames -show_entries stream=codec_type,width,height,"
                            "nb_read_frames,duration -of json " + quoted(mp4);
  const auto info = nlohmann::json::parse(output_of(probe), nullptr, false);
  ASSERT_FALSE(info.is_discarded()) << probe;
  bool video = false, audio = false;
  for (const auto& s : info.at("streams")) {
    if (s.at("codec_type") == "video") {
      video = true;
      EXPECT_EQ(s.at("width").get<int>(), 640 + 480);
      EXPECT_EQ(s.at("height").get<int>(), 480);
      EXPECT_EQ(std::stoi(s.at("nb_read_frames").get<std::string>()), kFrames);
    } else if (s.at("codec_type") == "audio") {
      audio = true;
      // The speech is 1.7 s: cut at the frames' 0.8 s (within an AAC frame or two).
      EXPECT_NEAR(std::stod(s.at("duration").get<std::string>()), kFrames / 25.0, 0.1);
    }
  }
  EXPECT_TRUE(video);
  EXPECT_TRUE(audio);
}

// Audio shorter than the video: frames past its end are solved without the phoneme term (the solve from
// the landmarks alone, warm-started from the previous frame: checked against the tracker's own solver);
// audio longer: every frame has it, the rest is unused. Either way one output frame per video frame.
TEST(TrackIo, AudioShorterOrLongerThanTheVideo) {
  REQUIRE_CLIP();
  const test::TempDir tmp;
  // The first 0.42 s of the utterance (frames 0-10).
  const std::vector<float> head(clip().utterance.samples.begin(),
                                clip().utterance.samples.begin() + std::ptrdiff_t(0.42 * clip().utterance.sample_rate));
  ASSERT_TRUE(save_wav(tmp / "short.wav", head, clip().utterance.sample_rate).ok());
  const auto shorter = track(clip().video, "--audio " + quoted(tmp / "short.wav"), tmp / "short.json");
  const auto longer = track(clip().video, "--audio " + quoted(clip().speech), tmp / "long.json");
  ASSERT_FALSE(shorter.is_discarded() || longer.is_discarded());
  ASSERT_EQ(shorter.at("frames").size(), std::size_t(kFrames));
  ASSERT_EQ(longer.at("frames").size(), std::size_t(kFrames));
  for (std::size_t i = 0; i < std::size_t(kFrames); ++i) {
    EXPECT_EQ(shorter["frames"][i].at("speech").get<bool>(), i / 25.0 <= 0.42) << "frame " << i;
    EXPECT_TRUE(longer["frames"][i].at("speech").get<bool>()) << "frame " << i;
  }

  // The same rule in the library: past the audio, the frame is exactly the video-only solve.
  auto model = load_face_model(std::string(PERSONA_ASSETS_BUILD_DIR) + "/face_model.bin");
  ASSERT_TRUE(model.ok()) << model.error().describe();
  auto map = animation::load_phoneme_map(std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json");
  ASSERT_TRUE(map.ok());
  Alignment alignment;
  alignment.phones = clip().utterance.phones;
  auto targets = face::PhonemeTargets::create(alignment, *map, 0.42);
  ASSERT_TRUE(targets.ok()) << targets.error().describe();
  auto source = open_video_file(clip().video);
  ASSERT_TRUE(source.ok());
  auto detector = make_dlib_landmark_detector();
  ASSERT_TRUE(detector.ok());
  face::TrackerConfig config;
  config.horizontal_fov_deg = 39.2;
  config.eyes_from_pupils = false;  // the solve alone: the eyes are written after it
  auto tracker = face::Tracker::create(*model, std::move(*detector), (*source)->width(), (*source)->height(), config);
  ASSERT_TRUE(tracker.ok()) << tracker.error().describe();
  std::optional<face::FrameState> previous;
  int past = 0, within = 0;
  for (;;) {
    auto next = (*source)->next();
    ASSERT_TRUE(next.ok());
    if (!next->has_value()) break;
    const auto target = targets->at((*next)->time_s);
    auto tracked = tracker->track(**next, target ? &*target : nullptr);
    ASSERT_TRUE(tracked.ok()) << tracked.error().describe();
    ASSERT_TRUE(tracked->landmarks.has_face() && tracked->solved);
    EXPECT_EQ(tracked->used_phonemes, target.has_value());
    if (previous) {
      auto video_only = tracker->solver()->solve(&tracked->landmarks.points, nullptr, *previous);
      ASSERT_TRUE(video_only.ok());
      const double diff = (video_only->coefficients - tracked->solved->coefficients).cwiseAbs().maxCoeff();
      if (target) {
        ++within;
        EXPECT_GT(diff, 1e-4) << "the phoneme term changed frame " << (*next)->time_s;
      } else {
        ++past;
        EXPECT_EQ(diff, 0.0) << "frame " << (*next)->time_s;
      }
    }
    previous = tracked->solved;
  }
  EXPECT_EQ(within, 10);  // frames 1-10 (0.04-0.40 s)
  EXPECT_EQ(past, kFrames - 11);
}

}  // namespace
}  // namespace persona
