#include "track_output.h"

#include <charconv>
#include <cmath>

#include <nlohmann/json.hpp>

#include "persona/tracker/animation_io.h"

namespace persona::cli {
namespace {

// The shortest text that reads back as the same number.
template <class T>
std::string shortest(T v) {
  char buf[32];
  const auto end = std::to_chars(buf, buf + sizeof buf, v).ptr;
  return std::string(buf, end);
}

std::string to_json(const std::vector<TrackRecord>& records, double fps, const std::string& mode) {
  nlohmann::json frames = nlohmann::json::array();
  for (const TrackRecord& r : records) {
    nlohmann::json f;
    f["t"] = r.t;
    f["confidence"] = r.confidence;
    f["speech"] = r.speech;
    f["landmarks"] = nlohmann::json::array();
    for (const glm::vec2& p : r.landmarks) f["landmarks"].push_back({p.x, p.y});
    if (r.solved) {
      f["rotation"] = r.solved->rotation;
      f["translation"] = r.solved->translation;
      f["coefficients"] = r.solved->coefficients;
      nlohmann::json named = nlohmann::json::object();
      for (std::size_t i = 0; i < kNumArkit; ++i) named[std::string(arkit_names()[i])] = r.solved->arkit[i];
      f["arkit"] = std::move(named);
    }
    frames.push_back(std::move(f));
  }
  nlohmann::json out;
  out["fps"] = fps;
  out["mode"] = mode;
  out["frames"] = std::move(frames);
  return out.dump() + "\n";
}

std::string to_csv(const std::vector<TrackRecord>& records) {
  std::string s = "t,confidence,rot_w,rot_x,rot_y,rot_z,tx,ty,tz";
  for (auto n : unit_names()) s += "," + std::string(n);
  // Unit and ARKit names overlap (jawOpen is both): the prefix keeps every column's name unique.
  for (auto n : arkit_names()) s += ",arkit_" + std::string(n);
  s += "\n";
  const std::size_t solved_columns = 4 + 3 + kNumUnits + kNumArkit;
  for (const TrackRecord& r : records) {
    s += shortest(r.t) + "," + shortest(r.confidence);
    if (r.solved) {
      auto add = [&s](const auto& values) {
        for (float v : values) s += "," + shortest(v);
      };
      add(r.solved->rotation);
      add(r.solved->translation);
      add(r.solved->coefficients);
      add(r.solved->arkit);
    } else {
      s += std::string(solved_columns, ',');
    }
    s += "\n";
  }
  return s;
}

}  // namespace

TrackRecord track_record(const face::TrackedFrame& frame) {
  TrackRecord r;
  r.t = animation::round_ms(frame.time_s);
  r.confidence = frame.landmarks.confidence;
  r.speech = frame.used_phonemes;
  if (frame.landmarks.has_face()) r.landmarks.assign(frame.landmarks.points.begin(), frame.landmarks.points.end());
  if (frame.face) {
    const FaceState& face = *frame.face;
    TrackRecord::Solved s;
    const auto& q = face.pose.rotation;  // x, y, z, w
    s.rotation = {q[3], q[0], q[1], q[2]};
    s.translation = face.pose.translation;
    s.coefficients = face.units;
    s.arkit = face.arkit();
    r.solved = s;
  }
  return r;
}

Result<void> write_track(const std::string& path, const std::vector<TrackRecord>& records, double fps,
                         const std::string& mode, OutputFormat format) {
  if (format != OutputFormat::json && format != OutputFormat::csv)
    return Error{ErrorCode::invalid_argument, "the track table is JSON or CSV", path};
  return animation::write_text_file(path, format == OutputFormat::csv ? to_csv(records) : to_json(records, fps, mode));
}

}  // namespace persona::cli
