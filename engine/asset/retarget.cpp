#include "persona/engine/retarget.h"

#include <cctype>
#include <algorithm>
#include <cmath>

#include "persona/core/log.h"

namespace persona {
namespace {

bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// "eyeblinkleft" also matches "eyeblinkl"; "...right" also "...r".
std::vector<std::string> arkit_keys(std::string_view arkit) {
  std::string key = normalize_target_name(arkit);
  std::vector<std::string> keys{key};
  if (ends_with(key, "left")) keys.push_back(key.substr(0, key.size() - 4) + "l");
  if (ends_with(key, "right")) keys.push_back(key.substr(0, key.size() - 5) + "r");
  return keys;
}

template <class F>
void for_each_target(const AvatarAsset& asset, F&& f) {
  for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
    const auto& names = asset.meshes[m].target_names;
    for (std::size_t t = 0; t < names.size(); ++t) f(names[t], TargetRef{static_cast<int>(m), static_cast<int>(t)});
  }
}

void set_weight(AvatarPose& pose, const TargetRef& r, float w) {
  if (r.mesh < 0 || static_cast<std::size_t>(r.mesh) >= pose.weights.size()) return;
  auto& ws = pose.weights[static_cast<std::size_t>(r.mesh)];
  if (r.target < 0 || static_cast<std::size_t>(r.target) >= ws.size()) return;
  ws[static_cast<std::size_t>(r.target)] = std::isfinite(w) ? w : 0.0f;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

std::string normalize_target_name(std::string_view name) {
  const auto dot = name.rfind('.');
  if (dot != std::string_view::npos) name = name.substr(dot + 1);
  std::string out;
  for (char c : name) {
    if (c == '_' || c == '-' || c == ' ') continue;
    out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return out;
}

ArkitBinding bind_arkit(const AvatarAsset& asset) {
  ArkitBinding b;
  std::multimap<std::string, TargetRef> by_key;
  for_each_target(asset, [&](const std::string& n, TargetRef r) { by_key.emplace(normalize_target_name(n), r); });
  const auto names = arkit_names();
  for (std::size_t a = 0; a < kNumArkit; ++a) {
    for (const auto& key : arkit_keys(names[a])) {
      auto [lo, hi] = by_key.equal_range(key);
      for (auto it = lo; it != hi; ++it) {
        auto& list = b.targets[a];
        if (std::find(list.begin(), list.end(), it->second) == list.end()) list.push_back(it->second);
      }
    }
    if (b.targets[a].empty()) b.missing.push_back(names[a]);
  }
  std::string missing;
  for (auto n : b.missing) missing += (missing.empty() ? "" : ", ") + std::string(n);
  log::info("{}: {} of {} ARKit shapes bound{}{}", asset.source, b.bound(), kNumArkit, missing.empty() ? "" : "; missing: ",
            missing);
  return b;
}

void apply_arkit_weights(const ArkitBinding& binding, std::span<const float, kNumArkit> weights, AvatarPose& pose) {
  for (std::size_t a = 0; a < kNumArkit; ++a) {
    for (const TargetRef& r : binding.targets[a]) set_weight(pose, r, weights[a]);
  }
}

NamedWeights::NamedWeights(const AvatarAsset& asset) {
  for_each_target(asset, [&](const std::string& n, TargetRef r) {
    exact_.emplace(n, r);
    normalized_.emplace(normalize_target_name(n), r);
  });
}

std::vector<TargetRef> NamedWeights::find(const std::string& name) const {
  std::vector<TargetRef> out;
  auto [lo, hi] = exact_.equal_range(name);
  for (auto it = lo; it != hi; ++it) out.push_back(it->second);
  if (!out.empty()) return out;
  std::vector<std::string> keys{normalize_target_name(name)};
  if (auto arkit = find_arkit(name)) keys = arkit_keys(persona::name(*arkit));
  for (const auto& key : keys) {
    auto [nlo, nhi] = normalized_.equal_range(key);
    for (auto it = nlo; it != nhi; ++it) out.push_back(it->second);
  }
  return out;
}

std::vector<std::string> NamedWeights::set(AvatarPose& pose, const std::map<std::string, float>& weights) {
  std::vector<std::string> fresh;
  for (const auto& [n, w] : weights) {
    const auto refs = find(n);
    if (refs.empty()) {
      if (reported_.insert(n).second) fresh.push_back(n);
      continue;
    }
    for (const auto& r : refs) set_weight(pose, r, w);
  }
  if (!fresh.empty()) log::warn("unknown morph target names ignored: {}", join(fresh));
  return fresh;
}

std::vector<std::string> set_weights_by_name(const AvatarAsset& asset, AvatarPose& pose,
                                             const std::map<std::string, float>& weights) {
  NamedWeights nw(asset);
  return nw.set(pose, weights);
}

}  // namespace persona
