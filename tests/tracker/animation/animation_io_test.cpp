#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "persona/tracker/animation.h"
#include "persona/tracker/animation_io.h"
#include "support/test_env.h"

using namespace persona;
using namespace persona::animation;

namespace {

std::vector<FaceState> sample_frames() {
  Alignment a;
  a.phones = {{"SIL", 0, 0.2}, {"TH", 0.2, 0.3}, {"IY", 0.3, 0.5}, {"SIL", 0.5, 0.8}};
  auto map = load_phoneme_map(std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json").value();
  return animate(a, map).value();
}

void expect_same(const std::vector<FaceState>& a, const std::vector<FaceState>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].frame, b[k].frame);
    EXPECT_NEAR(a[k].time_s, b[k].time_s, 0.5e-3);  // times are written to the millisecond
    EXPECT_EQ(a[k].units, b[k].units);  // exact: shortest round-trip formatting
    EXPECT_EQ(a[k].tongue_out, b[k].tongue_out);
  }
}

std::string read(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST(AnimationIo, JsonRoundTripsExactlyAndCarriesArkit) {
  const auto frames = sample_frames();
  ASSERT_GT(frames.size(), 10u);
  const std::string json = frames_to_json(frames, 30);
  expect_same(frames, parse_frames_json(json).value());
  auto doc = nlohmann::json::parse(json);
  EXPECT_EQ(doc["unit_names"].size(), kNumUnits);
  EXPECT_EQ(doc["arkit_names"].size(), kNumArkit);
  EXPECT_EQ(doc["arkit_names"][51], "tongueOut");
  const auto& f = doc["frames"][9];
  EXPECT_FLOAT_EQ(f["arkit"][51].get<float>(), frames[9].tongue_out);
  EXPECT_FLOAT_EQ(f["arkit"][static_cast<std::size_t>(Arkit::jawOpen)].get<float>(), frames[9].unit(Unit::jawOpen));
}

TEST(AnimationIo, TimesAreWrittenToTheMillisecond) {
  Alignment a;
  a.phones = {{"SIL", 0, 1.4649999999999999}, {"AA", 1.4649999999999999, 1.7000000000000002}};
  EXPECT_EQ(alignment_to_json(a)["phones"][1].dump(), R"({"end":1.7,"phone":"AA","start":1.465})");
  std::vector<FaceState> frames(2);
  frames[1].frame = 1;
  frames[1].time_s = 1.0 / 30.0;
  EXPECT_NE(frames_to_json(frames, 30).find("\"time\": 0.033,"), std::string::npos);
  EXPECT_NE(frames_to_csv(frames).find("\n1,0.033,"), std::string::npos);
  EXPECT_EQ(round_ms(1.4649999999999999), 1.465);
}

TEST(AnimationIo, CsvRoundTripsExactly) {
  const auto frames = sample_frames();
  const std::string csv = frames_to_csv(frames);
  EXPECT_EQ(csv.substr(0, 20), "frame,time,eyeBlink_");
  expect_same(frames, parse_frames_csv(csv).value());
  EXPECT_FALSE(parse_frames_csv("frame,time\n1,2\n").ok());
  EXPECT_FALSE(parse_frames_csv("").ok());
}

TEST(AnimationIo, WriteFramesPicksTheFormatByExtension) {
  const auto frames = sample_frames();
  const test::TempDir tmp;
  const auto& dir = tmp.path();
  const std::string j = (dir / "out.json").string(), c = (dir / "out.CSV").string();
  ASSERT_TRUE(write_frames(j, frames, 30).ok());
  ASSERT_TRUE(write_frames(c, frames, 30).ok());
  expect_same(frames, parse_frames_json(read(j)).value());
  expect_same(frames, parse_frames_csv(read(c)).value());
  EXPECT_FALSE(write_frames((dir / "out.txt").string(), frames, 30).ok());
  EXPECT_FALSE(write_frames((dir / "no" / "such" / "dir.json").string(), frames, 30).ok());
}

TEST(AnimationIo, ReadsTheAlignmentJsonOfPersonaAlign) {
  const std::string text = R"({"words": [{"word": "hi", "start": 0.1, "end": 0.4}],
    "phones": [{"phone": "SIL", "start": 0, "end": 0.1}, {"phone": "HH", "start": 0.1, "end": 0.2},
               {"phone": "AY", "start": 0.2, "end": 0.4}]})";
  auto a = parse_alignment_json(text);
  ASSERT_TRUE(a.ok()) << a.error().describe();
  ASSERT_EQ(a->phones.size(), 3u);
  EXPECT_EQ(a->phones[2].phone, "AY");
  EXPECT_DOUBLE_EQ(a->phones[2].end, 0.4);
  ASSERT_EQ(a->words.size(), 1u);
  EXPECT_EQ(a->words[0].word, "hi");
  EXPECT_FALSE(parse_alignment_json(R"({"words": []})").ok());
  EXPECT_FALSE(parse_alignment_json(R"({"phones": [{"phone": "AA", "start": 0.5, "end": 0.1}]})").ok());
  EXPECT_FALSE(parse_alignment_json(R"({"phones": [{"phone": "AA", "start": "x", "end": 0.1}]})").ok());
  EXPECT_FALSE(parse_alignment_json("[").ok());
  EXPECT_EQ(read_alignment_json("/nonexistent.json").error().code, ErrorCode::not_found);
}

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
  return cells;
}

// Live Link Face's header, spelled out here rather than built from the code under test.
const char* const kLiveLinkFaceHeader =
    "Timecode,BlendShapeCount,EyeBlinkLeft,EyeLookDownLeft,EyeLookInLeft,EyeLookOutLeft,EyeLookUpLeft,EyeSquintLeft,"
    "EyeWideLeft,EyeBlinkRight,EyeLookDownRight,EyeLookInRight,EyeLookOutRight,EyeLookUpRight,EyeSquintRight,"
    "EyeWideRight,JawForward,JawRight,JawLeft,JawOpen,MouthClose,MouthFunnel,MouthPucker,MouthRight,MouthLeft,"
    "MouthSmileLeft,MouthSmileRight,MouthFrownLeft,MouthFrownRight,MouthDimpleLeft,MouthDimpleRight,MouthStretchLeft,"
    "MouthStretchRight,MouthRollLower,MouthRollUpper,MouthShrugLower,MouthShrugUpper,MouthPressLeft,MouthPressRight,"
    "MouthLowerDownLeft,MouthLowerDownRight,MouthUpperUpLeft,MouthUpperUpRight,BrowDownLeft,BrowDownRight,BrowInnerUp,"
    "BrowOuterUpLeft,BrowOuterUpRight,CheekPuff,CheekSquintLeft,CheekSquintRight,NoseSneerLeft,NoseSneerRight,"
    "TongueOut,HeadYaw,HeadPitch,HeadRoll,LeftEyeYaw,LeftEyePitch,LeftEyeRoll,RightEyeYaw,RightEyePitch,RightEyeRoll";

// (x, y, z, w) of Ry(yaw) Rx(pitch) Rz(roll).
std::array<float, 4> yaw_pitch_roll_quat(double yaw, double pitch, double roll) {
  const double cy = std::cos(yaw / 2), sy = std::sin(yaw / 2), cp = std::cos(pitch / 2), sp = std::sin(pitch / 2),
               cr = std::cos(roll / 2), sr = std::sin(roll / 2);
  // (cy + sy j)(cp + sp i)(cr + sr k)
  const double w = cy * cp * cr + sy * sp * sr;
  const double x = cy * sp * cr + sy * cp * sr;
  const double y = sy * cp * cr - cy * sp * sr;
  const double z = cy * cp * sr - sy * sp * cr;
  return {float(x), float(y), float(z), float(w)};
}

}  // namespace

TEST(AnimationIo, LiveLinkTimecodes) {
  EXPECT_EQ(live_link_timecode(0.0, 30), "00:00:00:00.000");
  EXPECT_EQ(live_link_timecode(1.5, 30), "00:00:01:15.000");
  EXPECT_EQ(live_link_timecode(3661.0 + 29.0 / 30.0, 30), "01:01:01:29.000");
  EXPECT_EQ(live_link_timecode(0.033, 30), "00:00:00:00.990");  // between frames: the fraction
  EXPECT_EQ(live_link_timecode(1.0, 60), "00:00:01:00.000");
  EXPECT_EQ(live_link_timecode(2.0 / 60.0, 60), "00:00:00:02.000");
  // A rate that is not whole counts its frames against the whole rate: 30 frames at 29.97 is one second.
  EXPECT_EQ(live_link_timecode(30.0 / 29.97, 29.97), "00:00:01:00.000");
}

TEST(AnimationIo, HeadAnglesComeBackFromThePose) {
  HeadPose pose;
  pose.rotation = yaw_pitch_roll_quat(0.3, -0.2, 0.1);
  const auto ypr = head_yaw_pitch_roll(pose);
  EXPECT_NEAR(ypr[0], 0.3f, 1e-5f);
  EXPECT_NEAR(ypr[1], -0.2f, 1e-5f);
  EXPECT_NEAR(ypr[2], 0.1f, 1e-5f);
  const auto identity = head_yaw_pitch_roll(HeadPose{});
  for (float a : identity) EXPECT_EQ(a, 0.0f);
}

TEST(AnimationIo, ArkitCsvHasLiveLinkFacesColumnsAndParsesBack) {
  std::vector<FaceState> frames = sample_frames();
  ASSERT_GT(frames.size(), 10u);
  frames[5].pose.rotation = yaw_pitch_roll_quat(0.25, 0.05, -0.15);
  frames[5].has_pose = true;
  const std::string csv = frames_to_arkit_csv(frames, 30.0);
  std::istringstream in(csv);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, kLiveLinkFaceHeader);
  const std::vector<std::string> header = split(line);
  ASSERT_EQ(header.size(), 2 + kLiveLinkFaceValueCount);
  std::size_t row = 0;
  while (std::getline(in, line)) {
    ASSERT_LT(row, frames.size());
    const std::vector<std::string> cells = split(line);
    ASSERT_EQ(cells.size(), header.size()) << "row " << row;
    EXPECT_EQ(cells[0], live_link_timecode(frames[row].time_s, 30.0));
    EXPECT_EQ(cells[1], "61");
    // Every shape's value under its Live Link Face name, exactly.
    const auto weights = frames[row].arkit();
    for (std::size_t a = 0; a < kNumArkit; ++a) {
      std::string pascal(arkit_names()[a]);
      pascal[0] = char(std::toupper(static_cast<unsigned char>(pascal[0])));
      const auto col = std::find(header.begin(), header.end(), pascal) - header.begin();
      ASSERT_LT(std::size_t(col), header.size()) << pascal;
      EXPECT_EQ(std::stof(cells[std::size_t(col)]), weights[a]) << pascal << " row " << row;
    }
    const float yaw = std::stof(cells[54]), pitch = std::stof(cells[55]), roll = std::stof(cells[56]);
    if (row == 5) {
      EXPECT_NEAR(yaw, 0.25f, 1e-5f);
      EXPECT_NEAR(pitch, 0.05f, 1e-5f);
      EXPECT_NEAR(roll, -0.15f, 1e-5f);
    } else {
      EXPECT_EQ(yaw, 0.0f);
      EXPECT_EQ(pitch, 0.0f);
      EXPECT_EQ(roll, 0.0f);
    }
    for (std::size_t c = 57; c < cells.size(); ++c) EXPECT_EQ(cells[c], "0") << header[c];
    ++row;
  }
  EXPECT_EQ(row, frames.size());
  // The animation moves the jaw, so the JawOpen column is not all zeros.
  float peak = 0;
  for (const FaceState& f : frames) peak = std::max(peak, f.arkit()[std::size_t(Arkit::jawOpen)]);
  EXPECT_GT(peak, 0.05f);
}

TEST(AnimationIo, KnownScriptFieldsRoundTripAndOldFilesStillRead) {
  Alignment a;
  a.phones = {{"SIL", 0, 0.1}, {"HH", 0.1, 0.2}, {"AY", 0.2, 0.4}, {"SIL", 0.4, 1.2}};
  a.words = {{"hi", 0.1, 0.4, 1.0}, {"there", 0.4, 0.4, 1.0}};
  a.words[1].in_audio = false;
  a.unscripted = {{0.6, 1.1, "um well"}};
  a.script_matched = true;
  const nlohmann::json j = alignment_to_json(a);
  EXPECT_EQ(j["script_matched"], true);
  EXPECT_EQ(j["words"][1]["in_audio"], false);
  auto b = parse_alignment_json(j.dump());
  ASSERT_TRUE(b.ok()) << b.error().describe();
  ASSERT_EQ(b->words.size(), 2u);
  EXPECT_TRUE(b->words[0].in_audio);
  EXPECT_FALSE(b->words[1].in_audio);
  ASSERT_EQ(b->unscripted.size(), 1u);
  EXPECT_DOUBLE_EQ(b->unscripted[0].start, 0.6);
  EXPECT_DOUBLE_EQ(b->unscripted[0].end, 1.1);
  EXPECT_EQ(b->unscripted[0].heard, "um well");
  EXPECT_EQ(b->script_matched, std::optional<bool>(true));
  a.script_matched = false;
  EXPECT_EQ(parse_alignment_json(alignment_to_json(a).dump())->script_matched, std::optional<bool>(false));
  // A file from before these fields: every word in the audio, nothing else known.
  auto old = parse_alignment_json(R"({"words": [{"word": "hi", "start": 0.1, "end": 0.4, "confidence": 1}],
    "phones": [{"phone": "HH", "start": 0.1, "end": 0.2}]})");
  ASSERT_TRUE(old.ok());
  EXPECT_TRUE(old->words[0].in_audio);
  EXPECT_TRUE(old->unscripted.empty());
  EXPECT_FALSE(old->script_matched.has_value());
  // Other modes write none of them.
  EXPECT_FALSE(alignment_to_json(Alignment{}).contains("script_matched"));
  EXPECT_FALSE(parse_alignment_json(R"({"phones": [], "unscripted": [{"start": 1}]})").ok());
}
