#include "persona/tracker/animation_io.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace persona::animation {
namespace {

Error bad(std::string msg, std::string_view where) { return Error{ErrorCode::invalid_data, std::move(msg), std::string(where)}; }

Result<std::string> slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{ErrorCode::not_found, "cannot open the file", path};
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool number(const nlohmann::json& o, const char* key, double& out) {
  if (!o.contains(key) || !o[key].is_number()) return false;
  out = o[key].get<double>();
  return std::isfinite(out);
}

// Shortest text that reads back to the same float.
std::string fmt(float v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
std::string fmt(double v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

double round_ms(double t) { return std::round(t * 1000.0) / 1000.0; }

Result<Alignment> parse_alignment_json(std::string_view text, std::string_view source) {
  nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded()) return bad("not valid JSON", source);
  if (!doc.is_object() || !doc.contains("phones") || !doc["phones"].is_array())
    return bad("expected an object with a \"phones\" array", source);
  Alignment a;
  if (doc.contains("words")) {
    if (!doc["words"].is_array()) return bad("\"words\" must be an array", source);
    for (const auto& w : doc["words"]) {
      TimedWord tw;
      if (!w.is_object() || !w.contains("word") || !w["word"].is_string() || !number(w, "start", tw.start) ||
          !number(w, "end", tw.end))
        return bad("every word needs \"word\", \"start\" and \"end\"", source);
      tw.word = w["word"].get<std::string>();
      if (w.contains("confidence") && w["confidence"].is_number()) tw.confidence = w["confidence"].get<double>();
      if (w.contains("in_audio") && w["in_audio"].is_boolean()) tw.in_audio = w["in_audio"].get<bool>();
      a.words.push_back(std::move(tw));
    }
  }
  // Known-script results (absent from older files and from the other modes).
  if (doc.contains("unscripted")) {
    if (!doc["unscripted"].is_array()) return bad("\"unscripted\" must be an array", source);
    for (const auto& u : doc["unscripted"]) {
      UnscriptedSpeech us;
      if (!u.is_object() || !number(u, "start", us.start) || !number(u, "end", us.end))
        return bad("every unscripted stretch needs \"start\" and \"end\"", source);
      if (u.contains("heard") && u["heard"].is_string()) us.heard = u["heard"].get<std::string>();
      a.unscripted.push_back(std::move(us));
    }
  }
  if (doc.contains("script_matched") && doc["script_matched"].is_boolean())
    a.script_matched = doc["script_matched"].get<bool>();
  for (const auto& p : doc["phones"]) {
    TimedPhone tp;
    if (!p.is_object() || !p.contains("phone") || !p["phone"].is_string() || !number(p, "start", tp.start) ||
        !number(p, "end", tp.end))
      return bad("every phone needs \"phone\", \"start\" and \"end\"", source);
    if (tp.end < tp.start) return bad("a phone ends before it starts", source);
    tp.phone = p["phone"].get<std::string>();
    a.phones.push_back(std::move(tp));
  }
  return a;
}

Result<Alignment> read_alignment_json(const std::string& path) {
  auto text = slurp(path);
  if (!text) return text.error();
  return parse_alignment_json(text.value(), path);
}

nlohmann::json alignment_to_json(const Alignment& a) {
  nlohmann::json j;
  j["words"] = nlohmann::json::array();
  for (const auto& w : a.words)
    j["words"].push_back({{"word", w.word},
                          {"start", round_ms(w.start)},
                          {"end", round_ms(w.end)},
                          {"confidence", w.confidence},
                          {"in_audio", w.in_audio}});
  if (a.script_matched) {
    j["script_matched"] = *a.script_matched;
    j["unscripted"] = nlohmann::json::array();
    for (const auto& u : a.unscripted)
      j["unscripted"].push_back({{"start", round_ms(u.start)}, {"end", round_ms(u.end)}, {"heard", u.heard}});
  }
  j["phones"] = nlohmann::json::array();
  for (const auto& p : a.phones)
    j["phones"].push_back({{"phone", p.phone}, {"start", round_ms(p.start)}, {"end", round_ms(p.end)}});
  return j;
}

std::string frames_to_json(const std::vector<FaceState>& frames, double fps) {
  std::string s = "{\n  \"fps\": " + fmt(fps) + ",\n  \"unit_names\": [";
  for (std::size_t i = 0; i < kNumUnits; ++i) s += (i ? ", \"" : "\"") + std::string(unit_names()[i]) + "\"";
  s += "],\n  \"arkit_names\": [";
  for (std::size_t i = 0; i < kNumArkit; ++i) s += (i ? ", \"" : "\"") + std::string(arkit_names()[i]) + "\"";
  s += "],\n  \"frames\": [";
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const FaceState& st = frames[f];
    s += (f ? ",\n    " : "\n    ");
    s += "{\"frame\": " + std::to_string(st.frame) + ", \"time\": " + fmt(round_ms(st.time_s)) + ", \"units\": [";
    for (std::size_t i = 0; i < kNumUnits; ++i) s += (i ? ", " : "") + fmt(st.units[i]);
    s += "], \"tongue_out\": " + fmt(st.tongue_out) + ", \"arkit\": [";
    const auto ak = st.arkit();
    for (std::size_t i = 0; i < kNumArkit; ++i) s += (i ? ", " : "") + fmt(ak[i]);
    s += "]}";
  }
  s += "\n  ]\n}\n";
  return s;
}

std::string frames_to_csv(const std::vector<FaceState>& frames) {
  std::string s = "frame,time";
  for (auto n : unit_names()) s += "," + std::string(n);
  s += ",tongue_out";
  for (auto n : arkit_names()) s += "," + std::string(n);
  s += "\n";
  for (const FaceState& st : frames) {
    s += std::to_string(st.frame) + "," + fmt(round_ms(st.time_s));
    for (float v : st.units) s += "," + fmt(v);
    s += "," + fmt(st.tongue_out);
    for (float v : st.arkit()) s += "," + fmt(v);
    s += "\n";
  }
  return s;
}

Result<std::vector<FaceState>> parse_frames_json(std::string_view text, std::string_view source) {
  nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded()) return bad("not valid JSON", source);
  if (!doc.is_object() || !doc.contains("frames") || !doc["frames"].is_array())
    return bad("expected an object with a \"frames\" array", source);
  std::vector<FaceState> out;
  for (const auto& f : doc["frames"]) {
    FaceState st;
    double frame = 0, tongue = 0;
    if (!f.is_object() || !number(f, "frame", frame) || !number(f, "time", st.time_s) || !f.contains("units") ||
        !f["units"].is_array() || f["units"].size() != kNumUnits)
      return bad("every frame needs \"frame\", \"time\" and 46 \"units\"", source);
    st.frame = static_cast<std::uint64_t>(frame);
    for (std::size_t i = 0; i < kNumUnits; ++i) {
      if (!f["units"][i].is_number()) return bad("a unit value is not a number", source);
      st.units[i] = f["units"][i].get<float>();
    }
    if (number(f, "tongue_out", tongue)) st.tongue_out = static_cast<float>(tongue);
    out.push_back(st);
  }
  return out;
}

Result<std::vector<FaceState>> parse_frames_csv(std::string_view text, std::string_view source) {
  std::vector<FaceState> out;
  std::size_t pos = 0;
  bool header = true;
  std::size_t line_no = 0;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty()) continue;
    std::vector<std::string_view> cells;
    std::size_t c = 0;
    while (true) {
      std::size_t comma = line.find(',', c);
      cells.push_back(line.substr(c, comma == std::string_view::npos ? std::string_view::npos : comma - c));
      if (comma == std::string_view::npos) break;
      c = comma + 1;
    }
    const std::size_t expected = 2 + kNumUnits + 1 + kNumArkit;
    const std::string where = std::string(source) + ":" + std::to_string(line_no);
    if (header) {
      if (cells.size() < 3 + kNumUnits || cells[0] != "frame" || cells[1] != "time")
        return bad("expected the header frame,time,<units>,tongue_out,...", where);
      header = false;
      continue;
    }
    if (cells.size() != expected) return bad("expected " + std::to_string(expected) + " columns", where);
    std::vector<double> v(3 + kNumUnits);
    for (std::size_t i = 0; i < v.size(); ++i) {
      std::string cell(cells[i]);
      char* end = nullptr;
      v[i] = std::strtod(cell.c_str(), &end);
      if (cell.empty() || end != cell.c_str() + cell.size() || !std::isfinite(v[i]))
        return bad("column " + std::to_string(i + 1) + " is not a number", where);
    }
    FaceState st;
    st.frame = static_cast<std::uint64_t>(v[0]);
    st.time_s = v[1];
    for (std::size_t i = 0; i < kNumUnits; ++i) st.units[i] = static_cast<float>(v[2 + i]);
    st.tongue_out = static_cast<float>(v[2 + kNumUnits]);
    out.push_back(st);
  }
  if (header) return bad("no header line", source);
  return out;
}

std::span<const Arkit, kNumArkit> live_link_face_order() {
  using A = Arkit;
  static constexpr std::array<Arkit, kNumArkit> kOrder = {
      A::eyeBlinkLeft,     A::eyeLookDownLeft,     A::eyeLookInLeft,     A::eyeLookOutLeft,   A::eyeLookUpLeft,
      A::eyeSquintLeft,    A::eyeWideLeft,         A::eyeBlinkRight,     A::eyeLookDownRight, A::eyeLookInRight,
      A::eyeLookOutRight,  A::eyeLookUpRight,      A::eyeSquintRight,    A::eyeWideRight,     A::jawForward,
      A::jawRight,         A::jawLeft,             A::jawOpen,           A::mouthClose,       A::mouthFunnel,
      A::mouthPucker,      A::mouthRight,          A::mouthLeft,         A::mouthSmileLeft,   A::mouthSmileRight,
      A::mouthFrownLeft,   A::mouthFrownRight,     A::mouthDimpleLeft,   A::mouthDimpleRight, A::mouthStretchLeft,
      A::mouthStretchRight, A::mouthRollLower,     A::mouthRollUpper,    A::mouthShrugLower,  A::mouthShrugUpper,
      A::mouthPressLeft,   A::mouthPressRight,     A::mouthLowerDownLeft, A::mouthLowerDownRight, A::mouthUpperUpLeft,
      A::mouthUpperUpRight, A::browDownLeft,       A::browDownRight,     A::browInnerUp,      A::browOuterUpLeft,
      A::browOuterUpRight, A::cheekPuff,           A::cheekSquintLeft,   A::cheekSquintRight, A::noseSneerLeft,
      A::noseSneerRight,   A::tongueOut,
  };
  return kOrder;
}

std::string live_link_face_name(Arkit shape) {
  std::string s(name(shape));
  s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

std::string live_link_timecode(double t, double fps) {
  const long long per_second = std::max(1LL, std::llround(fps));
  // Thousandths of a frame since 0, so that a time on the frame grid gets ".000" despite rounding.
  const long long milli_frames = std::llround(std::max(0.0, t) * fps * 1000.0);
  const long long frames = milli_frames / 1000;
  const long long seconds = frames / per_second;
  char buf[48];
  std::snprintf(buf, sizeof buf, "%02lld:%02lld:%02lld:%02lld.%03lld", seconds / 3600, seconds / 60 % 60, seconds % 60,
                frames % per_second, milli_frames % 1000);
  return buf;
}

std::array<float, 3> head_yaw_pitch_roll(const HeadPose& pose) {
  const auto& q = pose.rotation;  // x, y, z, w
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  // The entries of R = Ry Rx Rz that isolate each angle: R12 = -sin(pitch), R02 / R22 = tan(yaw),
  // R10 / R11 = tan(roll).
  const double r02 = 2 * (x * z + w * y), r22 = 1 - 2 * (x * x + y * y);
  const double r12 = 2 * (y * z - w * x);
  const double r10 = 2 * (x * y + w * z), r11 = 1 - 2 * (x * x + z * z);
  return {static_cast<float>(std::atan2(r02, r22)), static_cast<float>(std::asin(std::clamp(-r12, -1.0, 1.0))),
          static_cast<float>(std::atan2(r10, r11))};
}

std::string frames_to_arkit_csv(const std::vector<FaceState>& frames, double fps) {
  std::string s = "Timecode,BlendShapeCount";
  for (Arkit a : live_link_face_order()) s += "," + live_link_face_name(a);
  s += ",HeadYaw,HeadPitch,HeadRoll,LeftEyeYaw,LeftEyePitch,LeftEyeRoll,RightEyeYaw,RightEyePitch,RightEyeRoll\n";
  for (const FaceState& st : frames) {
    s += live_link_timecode(st.time_s, fps) + "," + std::to_string(kLiveLinkFaceValueCount);
    const auto weights = st.arkit();
    for (Arkit a : live_link_face_order()) s += "," + fmt(weights[static_cast<std::size_t>(a)]);
    const std::array<float, 3> head = st.has_pose ? head_yaw_pitch_roll(st.pose) : std::array<float, 3>{};
    for (float v : head) s += "," + fmt(v);
    s += ",0,0,0,0,0,0\n";
  }
  return s;
}

Result<void> write_frames(const std::string& path, const std::vector<FaceState>& frames, double fps) {
  std::string ext;
  if (auto dot = path.rfind('.'); dot != std::string::npos) ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  std::string body;
  if (ext == "json") {
    body = frames_to_json(frames, fps);
  } else if (ext == "csv") {
    body = frames_to_csv(frames);
  } else {
    return Error{ErrorCode::invalid_argument, "the output must end in .json or .csv", path};
  }
  return write_text_file(path, body);
}

Result<void> write_text_file(const std::string& path, std::string_view body) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return Error{ErrorCode::io, "cannot open the output for writing", path};
  out << body;
  out.flush();
  if (!out) return Error{ErrorCode::io, "cannot write the output", path};
  return {};
}

}  // namespace persona::animation
