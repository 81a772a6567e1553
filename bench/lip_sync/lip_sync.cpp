#include "lip_sync.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "persona/assets/face_model.h"
#include "persona/engine/deform.h"
#include "persona/engine/gltf_loader.h"

namespace persona::bench {
namespace {

// iBUG 68 (0-based): mouth corners, outer lower middle, inner lip pairs (upper, lower).
constexpr int kCornerR = 48, kCornerL = 54, kLowerOuter = 57;
constexpr std::array<std::pair<int, int>, 3> kInnerPairs{{{61, 67}, {62, 66}, {63, 65}}};
constexpr float kIncisorHalfWidth = 0.012f;  // central and lateral incisors (m)

// Weight of joint node `jaw` at vertex v of a skinned primitive.
float jaw_weight(const Primitive& prim, const Skin& skin, int jaw, std::size_t v) {
  float w = 0;
  for (int i = 0; i < 4; ++i)
    if (skin.joints.at(prim.joints[v][i]) == jaw) w += prim.weights[v][i];
  return w;
}

// Distance from p to triangle abc (Ericson, Real-Time Collision Detection, 5.1.5).
float point_triangle_distance(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
  const glm::vec3 ab = b - a, ac = c - a, ap = p - a;
  const float d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return glm::length(p - a);
  const glm::vec3 bp = p - b;
  const float d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return glm::length(p - b);
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return glm::length(p - (a + ab * (d1 / (d1 - d3))));
  const glm::vec3 cp = p - c;
  const float d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return glm::length(p - c);
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return glm::length(p - (a + ac * (d2 / (d2 - d6))));
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return glm::length(p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)))));
  const float denom = 1.0f / (va + vb + vc);
  return glm::length(p - (a + ab * (vb * denom) + ac * (vc * denom)));
}

}  // namespace

Result<MouthGauge> MouthGauge::load(const std::string& glb_path) {
  auto asset = load_gltf(glb_path);
  if (!asset) return asset.error();
  auto annotation = read_landmark_annotation(glb_path);
  if (!annotation) return annotation.error();
  const AvatarAsset& a = *asset.value();
  MouthGauge g;
  g.asset_ = asset.value();
  g.binding_ = bind_arkit(a);
  g.landmarks_ = annotation->landmarks;
  g.mesh_ = annotation->mesh;
  g.face_primitive_ = annotation->primitive;
  if (annotation->mesh < 0 || annotation->mesh >= int(a.meshes.size()))
    return Error{ErrorCode::invalid_data, "the landmark annotation names no mesh of the file", glb_path};
  const Mesh& mesh = a.meshes[std::size_t(annotation->mesh)];
  if (annotation->primitive < 0 || annotation->primitive >= int(mesh.primitives.size()))
    return Error{ErrorCode::invalid_data, "the landmark annotation names no primitive of its mesh", glb_path};
  int jaw = -1, skin = -1;
  for (std::size_t n = 0; n < a.nodes.size(); ++n) {
    if (a.nodes[n].name == "jaw") jaw = int(n);
    if (a.nodes[n].mesh == annotation->mesh) skin = a.nodes[n].skin;
  }
  if (jaw < 0 || skin < 0) return Error{ErrorCode::invalid_data, "no skinned head with a \"jaw\" joint", glb_path};
  const Skin& sk = a.skins[std::size_t(skin)];
  for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
    const int m = mesh.primitives[p].material;
    if (m >= 0 && a.materials[std::size_t(m)].name == "teeth") g.teeth_primitive_ = int(p);
  }
  if (g.teeth_primitive_ < 0) return Error{ErrorCode::invalid_data, "no primitive with the \"teeth\" material", glb_path};

  // The lower lip at rest: jaw-borne skin between the mouth line and the lower vermilion border,
  // over the incisors' width, on the front of the face.
  const Primitive& face = mesh.primitives[std::size_t(annotation->primitive)];
  const Primitive& teeth = mesh.primitives[std::size_t(g.teeth_primitive_)];
  if (face.joints.empty() || teeth.joints.empty())
    return Error{ErrorCode::invalid_data, "the face or the teeth are not skinned", glb_path};
  const glm::vec3 inner = face.positions[std::size_t(g.landmarks_[66])];
  const glm::vec3 outer = face.positions[std::size_t(g.landmarks_[kLowerOuter])];
  for (std::size_t v = 0; v < face.positions.size(); ++v) {
    const glm::vec3& p = face.positions[v];
    if (jaw_weight(face, sk, jaw, v) > 0.5f && std::abs(p.x - inner.x) <= kIncisorHalfWidth &&
        p.y <= inner.y + 1e-4f && p.y >= outer.y - 1e-3f && p.z >= inner.z - 3e-3f)
      g.lower_lip_.push_back(int(v));
  }
  // The upper incisors: head-borne teeth in front of the mouth's middle.
  auto incisor = [&](std::uint32_t v) {
    return jaw_weight(teeth, sk, jaw, v) < 0.5f && std::abs(teeth.positions[v].x - inner.x) <= kIncisorHalfWidth;
  };
  for (std::size_t t = 0; t + 2 < teeth.indices.size(); t += 3)
    if (incisor(teeth.indices[t]) && incisor(teeth.indices[t + 1]) && incisor(teeth.indices[t + 2]))
      g.upper_incisors_.push_back({int(teeth.indices[t]), int(teeth.indices[t + 1]), int(teeth.indices[t + 2])});
  if (g.lower_lip_.empty() || g.upper_incisors_.empty())
    return Error{ErrorCode::invalid_data, "no lower lip or upper incisors found", glb_path};
  return g;
}

Mouth MouthGauge::measure(const FaceState& face) const {
  AvatarPose pose = AvatarPose::rest(*asset_);
  apply_arkit_weights(binding_, face.arkit(), pose);
  const auto deformed = deform_cpu(*asset_, pose);
  const DeformedInstance* head = nullptr;
  for (const auto& d : deformed)
    if (d.instance.mesh == mesh_) head = &d;
  auto world = [&](int prim, int v) {  // mm
    const glm::vec3 p = head->primitives[std::size_t(prim)].positions[std::size_t(v)];
    return glm::vec3(head->model * glm::vec4(p, 1.0f)) * 1000.0f;
  };
  auto lm = [&](int l) { return world(face_primitive_, landmarks_[std::size_t(l)]); };
  Mouth m;
  m.lip_gap = -std::numeric_limits<double>::infinity();
  for (auto [u, l] : kInnerPairs) m.lip_gap = std::max(m.lip_gap, double(lm(u).y - lm(l).y));
  m.width = glm::length(lm(kCornerL) - lm(kCornerR));
  m.inner_opening = double(lm(62).y - lm(66).y) / double(glm::length(lm(45) - lm(36)));
  std::vector<glm::vec3> lip;
  for (int v : lower_lip_) lip.push_back(world(face_primitive_, v));
  float best = std::numeric_limits<float>::max();
  for (const auto& [a, b, c] : upper_incisors_) {
    const glm::vec3 pa = world(teeth_primitive_, a), pb = world(teeth_primitive_, b), pc = world(teeth_primitive_, c);
    for (const glm::vec3& p : lip) best = std::min(best, point_triangle_distance(p, pa, pb, pc));
  }
  m.lip_to_teeth = double(best);
  return m;
}

void score_utterance(const std::vector<TimedPhone>& phones, const std::vector<Mouth>& frames, double fps,
                     const std::string& text, LipSyncTally& tally) {
  if (frames.empty()) return;
  for (const TimedPhone& ph : phones) {
    const std::string& p = ph.phone;
    std::vector<const Mouth*> in;
    for (auto k = static_cast<std::size_t>(std::max(0.0, std::ceil(ph.start * fps - 1e-9)));
         k < frames.size() && double(k) / fps < ph.end; ++k)
      in.push_back(&frames[k]);
    if (in.empty()) {
      const auto k = static_cast<std::size_t>(std::llround(0.5 * (ph.start + ph.end) * fps));
      in.push_back(&frames[std::min(k, frames.size() - 1)]);
    }
    auto lowest = [&](double Mouth::*field) {
      double v = std::numeric_limits<double>::infinity();
      for (const Mouth* m : in) v = std::min(v, m->*field);
      return v;
    };
    auto highest = [&](double Mouth::*field) {
      double v = -std::numeric_limits<double>::infinity();
      for (const Mouth* m : in) v = std::max(v, m->*field);
      return v;
    };
    if (p == "P" || p == "B" || p == "M") {
      const double gap = lowest(&Mouth::lip_gap);
      const bool closed = gap <= kClosedGapMm;
      ++tally.bilabials;
      tally.bilabials_closed += closed;
      if (ph.end - ph.start >= 0.040) {
        ++tally.bilabials_40ms;
        tally.bilabials_40ms_closed += closed;
      }
      if (gap > tally.worst_bilabial_gap) {
        tally.worst_bilabial_gap = gap;
        char where[64];
        std::snprintf(where, sizeof where, " at %.3f s (%.0f ms) in '", ph.start, 1000 * (ph.end - ph.start));
        tally.worst_bilabial = p + where + text + "'";
      }
    } else if (p == "F" || p == "V") {
      const double d = lowest(&Mouth::lip_to_teeth);
      ++tally.labiodentals;
      tally.labiodentals_touching += d <= kLipToTeethMm;
      tally.worst_labiodental = std::max(tally.worst_labiodental, d);
    } else if (p == "SIL") {
      // The line's end: its last frame; a long pause inside the line: its middle frame.
      const bool last = &ph == &phones.back();
      if (!last && (&ph == &phones.front() || ph.end - ph.start < kRestingPauseS)) continue;
      const auto k = last ? frames.size() - 1 : static_cast<std::size_t>(std::llround(0.5 * (ph.start + ph.end) * fps));
      const double gap = frames[std::min(k, frames.size() - 1)].lip_gap;
      ++tally.pauses;
      tally.pauses_closed += gap <= kClosedGapMm;
      tally.pause_gap_sum += gap;
      if (gap > tally.worst_pause_gap) {
        tally.worst_pause_gap = gap;
        char where[96];
        std::snprintf(where, sizeof where, "%.2f mm at %.3f s, %.0f ms of silence after ", gap, double(k) / fps,
                      1000 * (ph.end - ph.start));
        tally.worst_pause = where + (&ph == &phones.front() ? std::string("nothing") : (&ph - 1)->phone) + " in '" + text + "'";
      }
    }
    if (is_vowel(p)) {
      auto& s = tally.vowel_opening[p];
      s.first += highest(&Mouth::lip_gap);
      ++s.second;
    }
    if (p == "OW" || p == "UW" || p == "W") {
      auto& s = tally.width[p];
      s.first += lowest(&Mouth::width);
      ++s.second;
    } else if (p == "IY" || p == "EH") {
      auto& s = tally.width[p];
      s.first += highest(&Mouth::width);
      ++s.second;
    }
  }
}

}  // namespace persona::bench
