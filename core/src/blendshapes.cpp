#include "persona/core/blendshapes.h"

#include <algorithm>

namespace persona {
namespace {

constexpr std::array<std::string_view, kNumUnits> kUnitNames = {
    "eyeBlink_L", "eyeBlink_R", "eyeSquint_L", "eyeSquint_R", "eyeDown_L", "eyeDown_R", "eyeIn_L", "eyeIn_R",
    "eyeOut_L", "eyeOut_R", "eyeUp_L", "eyeUp_R", "eyeWide_L", "eyeWide_R",
    "browDown_L", "browDown_R", "browInnerUp", "browOuterUp_L", "browOuterUp_R",
    "jawForward", "jawLeft", "jawOpen", "jawRight",
    "mouthLeft", "mouthRight", "mouthFrown_L", "mouthFrown_R", "mouthSmile_L", "mouthSmile_R",
    "mouthDimple_L", "mouthDimple_R", "lipsStretch_L", "lipsStretch_R",
    "lipsUpperClose", "lipsLowerClose", "lipsUpperUp", "lipsLowerDown", "lipsUpperOpen", "lipsLowerOpen",
    "lipsFunnel", "lipsPucker", "chinLowerRaise", "chinUpperRaise", "sneer", "puff", "cheekSquint",
};

constexpr std::array<std::string_view, kNumArkit> kArkitNames = {
    "browDownLeft", "browDownRight", "browInnerUp", "browOuterUpLeft", "browOuterUpRight", "cheekPuff",
    "cheekSquintLeft", "cheekSquintRight", "eyeBlinkLeft", "eyeBlinkRight", "eyeLookDownLeft", "eyeLookDownRight",
    "eyeLookInLeft", "eyeLookInRight", "eyeLookOutLeft", "eyeLookOutRight", "eyeLookUpLeft", "eyeLookUpRight",
    "eyeSquintLeft", "eyeSquintRight", "eyeWideLeft", "eyeWideRight", "jawForward", "jawLeft", "jawOpen", "jawRight",
    "mouthClose", "mouthDimpleLeft", "mouthDimpleRight", "mouthFrownLeft", "mouthFrownRight", "mouthFunnel",
    "mouthLeft", "mouthLowerDownLeft", "mouthLowerDownRight", "mouthPressLeft", "mouthPressRight", "mouthPucker",
    "mouthRight", "mouthRollLower", "mouthRollUpper", "mouthShrugLower", "mouthShrugUpper", "mouthSmileLeft",
    "mouthSmileRight", "mouthStretchLeft", "mouthStretchRight", "mouthUpperUpLeft", "mouthUpperUpRight",
    "noseSneerLeft", "noseSneerRight", "tongueOut",
};

// Which unit drives each ARKit shape. The FaceWarehouse units whose ARKit counterpart is not a
// one-to-one match are documented in docs/blendshapes.md (lips open -> shrug, chin raises -> press
// and close).
struct Source {
  Arkit arkit;
  Unit unit;
};
constexpr Source kSources[] = {
    {Arkit::browDownLeft, Unit::browDown_L},         {Arkit::browDownRight, Unit::browDown_R},
    {Arkit::browInnerUp, Unit::browInnerUp},         {Arkit::browOuterUpLeft, Unit::browOuterUp_L},
    {Arkit::browOuterUpRight, Unit::browOuterUp_R},  {Arkit::cheekPuff, Unit::puff},
    {Arkit::cheekSquintLeft, Unit::cheekSquint},     {Arkit::cheekSquintRight, Unit::cheekSquint},
    {Arkit::eyeBlinkLeft, Unit::eyeBlink_L},         {Arkit::eyeBlinkRight, Unit::eyeBlink_R},
    {Arkit::eyeLookDownLeft, Unit::eyeDown_L},       {Arkit::eyeLookDownRight, Unit::eyeDown_R},
    {Arkit::eyeLookInLeft, Unit::eyeIn_L},           {Arkit::eyeLookInRight, Unit::eyeIn_R},
    {Arkit::eyeLookOutLeft, Unit::eyeOut_L},         {Arkit::eyeLookOutRight, Unit::eyeOut_R},
    {Arkit::eyeLookUpLeft, Unit::eyeUp_L},           {Arkit::eyeLookUpRight, Unit::eyeUp_R},
    {Arkit::eyeSquintLeft, Unit::eyeSquint_L},       {Arkit::eyeSquintRight, Unit::eyeSquint_R},
    {Arkit::eyeWideLeft, Unit::eyeWide_L},           {Arkit::eyeWideRight, Unit::eyeWide_R},
    {Arkit::jawForward, Unit::jawForward},           {Arkit::jawLeft, Unit::jawLeft},
    {Arkit::jawOpen, Unit::jawOpen},                 {Arkit::jawRight, Unit::jawRight},
    {Arkit::mouthClose, Unit::chinUpperRaise},       {Arkit::mouthDimpleLeft, Unit::mouthDimple_L},
    {Arkit::mouthDimpleRight, Unit::mouthDimple_R},  {Arkit::mouthFrownLeft, Unit::mouthFrown_L},
    {Arkit::mouthFrownRight, Unit::mouthFrown_R},    {Arkit::mouthFunnel, Unit::lipsFunnel},
    {Arkit::mouthLeft, Unit::mouthLeft},             {Arkit::mouthLowerDownLeft, Unit::lipsLowerDown},
    {Arkit::mouthLowerDownRight, Unit::lipsLowerDown}, {Arkit::mouthPressLeft, Unit::chinLowerRaise},
    {Arkit::mouthPressRight, Unit::chinLowerRaise},  {Arkit::mouthPucker, Unit::lipsPucker},
    {Arkit::mouthRight, Unit::mouthRight},           {Arkit::mouthRollLower, Unit::lipsLowerClose},
    {Arkit::mouthRollUpper, Unit::lipsUpperClose},   {Arkit::mouthShrugLower, Unit::lipsLowerOpen},
    {Arkit::mouthShrugUpper, Unit::lipsUpperOpen},   {Arkit::mouthSmileLeft, Unit::mouthSmile_L},
    {Arkit::mouthSmileRight, Unit::mouthSmile_R},    {Arkit::mouthStretchLeft, Unit::lipsStretch_L},
    {Arkit::mouthStretchRight, Unit::lipsStretch_R}, {Arkit::mouthUpperUpLeft, Unit::lipsUpperUp},
    {Arkit::mouthUpperUpRight, Unit::lipsUpperUp},   {Arkit::noseSneerLeft, Unit::sneer},
    {Arkit::noseSneerRight, Unit::sneer},
};
static_assert(std::size(kSources) == kNumArkit - 1, "every ARKit shape but tongueOut has a source");

template <class E, std::size_t N>
std::optional<E> find_in(const std::array<std::string_view, N>& names, std::string_view n) {
  auto it = std::find(names.begin(), names.end(), n);
  if (it == names.end()) return std::nullopt;
  return static_cast<E>(it - names.begin());
}

}  // namespace

std::span<const std::string_view, kNumUnits> unit_names() { return kUnitNames; }
std::span<const std::string_view, kNumArkit> arkit_names() { return kArkitNames; }
std::string_view name(Unit u) { return kUnitNames[static_cast<std::size_t>(u)]; }
std::string_view name(Arkit a) { return kArkitNames[static_cast<std::size_t>(a)]; }
std::optional<Unit> find_unit(std::string_view n) { return find_in<Unit>(kUnitNames, n); }
std::optional<Arkit> find_arkit(std::string_view n) { return find_in<Arkit>(kArkitNames, n); }

std::optional<Unit> arkit_source(Arkit a) {
  for (const auto& s : kSources) {
    if (s.arkit == a) return s.unit;
  }
  return std::nullopt;
}

std::array<float, kNumArkit> units_to_arkit(std::span<const float, kNumUnits> units, float tongue_out) {
  std::array<float, kNumArkit> out{};
  for (const auto& s : kSources) out[static_cast<std::size_t>(s.arkit)] = units[static_cast<std::size_t>(s.unit)];
  out[static_cast<std::size_t>(Arkit::tongueOut)] = tongue_out;
  return out;
}

}  // namespace persona
