#pragma once
// The two blendshape vocabularies persona speaks and the one linear map between them.
//
//  * FACS units (46, FaceWarehouse / Faceshift semantics): what the tracker solves for — the paper's
//    expression coefficients b, each in [0, 1].
//  * ARKit shapes (52): what game avatars ship as morph targets.
//
// Every ARKit shape except tongueOut is driven by exactly one unit, with weight 1 (a unit that is
// symmetric in FaceWarehouse, e.g. "sneer", drives both sides). tongueOut has no FaceWarehouse
// source; FaceState carries it as a separate channel. See docs/blendshapes.md.
#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string_view>

namespace persona {

inline constexpr std::size_t kNumUnits = 46;
inline constexpr std::size_t kNumArkit = 52;

// The 46 units, in the order of the coefficient vector b.
enum class Unit : std::size_t {
  eyeBlink_L, eyeBlink_R, eyeSquint_L, eyeSquint_R, eyeDown_L, eyeDown_R, eyeIn_L, eyeIn_R,
  eyeOut_L, eyeOut_R, eyeUp_L, eyeUp_R, eyeWide_L, eyeWide_R,
  browDown_L, browDown_R, browInnerUp, browOuterUp_L, browOuterUp_R,
  jawForward, jawLeft, jawOpen, jawRight,
  mouthLeft, mouthRight, mouthFrown_L, mouthFrown_R, mouthSmile_L, mouthSmile_R,
  mouthDimple_L, mouthDimple_R, lipsStretch_L, lipsStretch_R,
  lipsUpperClose, lipsLowerClose, lipsUpperUp, lipsLowerDown, lipsUpperOpen, lipsLowerOpen,
  lipsFunnel, lipsPucker, chinLowerRaise, chinUpperRaise, sneer, puff, cheekSquint,
};

// The 52 ARKit shapes, in Apple's alphabetical order.
enum class Arkit : std::size_t {
  browDownLeft, browDownRight, browInnerUp, browOuterUpLeft, browOuterUpRight, cheekPuff,
  cheekSquintLeft, cheekSquintRight, eyeBlinkLeft, eyeBlinkRight, eyeLookDownLeft, eyeLookDownRight,
  eyeLookInLeft, eyeLookInRight, eyeLookOutLeft, eyeLookOutRight, eyeLookUpLeft, eyeLookUpRight,
  eyeSquintLeft, eyeSquintRight, eyeWideLeft, eyeWideRight, jawForward, jawLeft, jawOpen, jawRight,
  mouthClose, mouthDimpleLeft, mouthDimpleRight, mouthFrownLeft, mouthFrownRight, mouthFunnel,
  mouthLeft, mouthLowerDownLeft, mouthLowerDownRight, mouthPressLeft, mouthPressRight, mouthPucker,
  mouthRight, mouthRollLower, mouthRollUpper, mouthShrugLower, mouthShrugUpper, mouthSmileLeft,
  mouthSmileRight, mouthStretchLeft, mouthStretchRight, mouthUpperUpLeft, mouthUpperUpRight,
  noseSneerLeft, noseSneerRight, tongueOut,
};

std::span<const std::string_view, kNumUnits> unit_names();
std::span<const std::string_view, kNumArkit> arkit_names();
std::string_view name(Unit u);
std::string_view name(Arkit a);
// Exact (case-sensitive) look-ups of the canonical names.
std::optional<Unit> find_unit(std::string_view name);
std::optional<Arkit> find_arkit(std::string_view name);

// The unit that drives an ARKit shape (nullopt for tongueOut).
std::optional<Unit> arkit_source(Arkit a);

// 46 unit coefficients (+ tongue) -> 52 ARKit weights. Exact: arkit[a] = units[arkit_source(a)].
std::array<float, kNumArkit> units_to_arkit(std::span<const float, kNumUnits> units, float tongue_out = 0.0f);

}  // namespace persona
