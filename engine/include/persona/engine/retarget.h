#pragma once
// Binding the 52 ARKit shapes (persona/core/blendshapes.h) to an avatar's morph targets by name.
// Exporters decorate names, so matching is on a normalised key: everything up to the last '.' is
// dropped ("blendShape1.jawOpen"), letters are lower-cased and '_', '-', ' ' removed ("jaw_open",
// "JawOpen"), and a trailing "l"/"r" stands for "left"/"right" ("mouthSmile_L" = mouthSmileLeft).
// An avatar may lack any number of shapes: it still binds, and the missing names are listed.
#include <array>
#include <map>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "persona/core/blendshapes.h"
#include "persona/engine/avatar_asset.h"
#include "persona/engine/deform.h"

namespace persona {

struct TargetRef {
  int mesh = -1;
  int target = -1;
  bool operator==(const TargetRef&) const = default;
};

struct ArkitBinding {
  std::array<std::vector<TargetRef>, kNumArkit> targets;  // per ARKit shape: every target it drives
  std::vector<std::string_view> missing;                 // ARKit names with no target, in ARKit order
  std::size_t bound() const { return kNumArkit - missing.size(); }
};

// The normalised matching key of a target name (see the top of this file).
std::string normalize_target_name(std::string_view name);

// Matches every morph target of every mesh against the ARKit names. Logs one info line with the
// number bound and the missing names.
ArkitBinding bind_arkit(const AvatarAsset& asset);

// Writes the 52 weights into `pose` for the bound targets (other weights are kept).
void apply_arkit_weights(const ArkitBinding& binding, std::span<const float, kNumArkit> weights, AvatarPose& pose);

// Sets weights by target name (exact name first, else the normalised key; every matching target of
// every mesh is set). Unknown names are ignored; each is reported (returned and logged in one
// warning) only the first time this object sees it, so calling it every frame does not flood the log.
class NamedWeights {
 public:
  explicit NamedWeights(const AvatarAsset& asset);
  std::vector<std::string> set(AvatarPose& pose, const std::map<std::string, float>& weights);

 private:
  std::vector<TargetRef> find(const std::string& name) const;
  std::multimap<std::string, TargetRef> exact_;
  std::multimap<std::string, TargetRef> normalized_;
  std::set<std::string> reported_;
};

// One-shot form of NamedWeights::set: returns the unknown names (logged in one warning).
std::vector<std::string> set_weights_by_name(const AvatarAsset& asset, AvatarPose& pose,
                                             const std::map<std::string, float>& weights);

}  // namespace persona
