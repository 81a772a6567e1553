#pragma once
// Lip-sync articulation measured on the reference head: the audio path's frames drive the avatar,
// which is deformed on the CPU exactly as the engine deforms it (deform_cpu), and the mouth is
// measured on that mesh in millimetres. Per phone of the truth (flite's exact phone times):
// bilabials P B M must bring the inner lips together, labiodentals F V the lower lip to the upper
// incisors; rounded and spread phones are compared by mouth width, vowels by their opening, pauses
// by the mouth at rest. Results: docs/lip_sync.md.
#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "persona/core/error.h"
#include "persona/core/face_state.h"
#include "persona/engine/avatar_asset.h"
#include "persona/engine/retarget.h"
#include "persona/tracker/phones.h"

namespace persona::bench {

// The mouth in one pose (mm).
struct Mouth {
  double lip_gap = 0;      // inner lips: the largest vertical opening of the three upper/lower pairs (iBUG 61-67,
                           // 62-66, 63-65); <= 0 when they meet or press past each other
  double width = 0;        // corner to corner (iBUG 48-54)
  double lip_to_teeth = 0; // nearest lower-lip vertex to the upper incisors' edge
  double inner_opening = 0; // the middle inner-lip pair (62-66) over the outer eye corners (36-45): what
                            // real_faces.h reads from a video's landmarks
};

// The reference head (or any avatar with its landmark annotation and a jaw joint) as a ruler.
class MouthGauge {
 public:
  // Errors: the file does not load, has no landmark annotation, no "jaw" joint or no teeth primitive.
  static Result<MouthGauge> load(const std::string& glb_path);
  Mouth measure(const FaceState& face) const;

 private:
  std::shared_ptr<const AvatarAsset> asset_;
  ArkitBinding binding_;
  std::array<int, 68> landmarks_{};
  std::vector<int> lower_lip_;           // skin vertices of the lower lip (jaw-borne, inside the lip contour)
  std::vector<std::array<int, 3>> upper_incisors_;  // teeth triangles of the upper central and lateral incisors
  int mesh_ = 0, face_primitive_ = 0, teeth_primitive_ = -1;
};

// What a set of utterances scored, phone by phone. Frames are at k / fps; a phone's frames are those
// with start <= t < end, or the nearest one to its middle when none falls inside.
struct LipSyncTally {
  int bilabials = 0, bilabials_closed = 0;  // lip gap <= 1 mm in some frame of the phone
  int bilabials_40ms = 0, bilabials_40ms_closed = 0;
  double worst_bilabial_gap = -1e9;  // the largest per-phone minimum gap
  std::string worst_bilabial;        // where: "<phone> at <t> s in '<text>'"
  int labiodentals = 0, labiodentals_touching = 0;  // lip to teeth <= 2 mm in some frame
  double worst_labiodental = -1e9;
  // Per vowel: the sum of each phone's peak opening and the count.
  std::map<std::string, std::pair<double, int>> vowel_opening;
  // Mouth width: per phone the narrowest frame for rounded OW UW W, the widest for spread IY EH.
  std::map<std::string, std::pair<double, int>> width;
  // The mouth at rest: the lip gap at each line's last frame (when the line ends in silence) and in the
  // middle of every pause inside a line that lasts at least kRestingPauseS.
  int pauses = 0, pauses_closed = 0;
  double pause_gap_sum = 0;
  double worst_pause_gap = -1e9;
  std::string worst_pause;  // where: "<t> s, <pause> ms of silence after <phone>, in '<text>'"

  double closure_rate() const { return bilabials ? double(bilabials_closed) / bilabials : 0.0; }
  double labiodental_rate() const { return labiodentals ? double(labiodentals_touching) / labiodentals : 0.0; }
  static double mean(const std::pair<double, int>& s) { return s.second ? s.first / s.second : 0.0; }
};

inline constexpr double kClosedGapMm = 1.0;      // lips meet
inline constexpr double kLipToTeethMm = 2.0;     // lower lip at the upper incisors
inline constexpr double kRestingPauseS = 0.350;  // pauses at least this long go to rest (animation.h)

// Scores one utterance's frames (frames[k] at k / fps) against its true phones.
void score_utterance(const std::vector<TimedPhone>& phones, const std::vector<Mouth>& frames, double fps,
                     const std::string& text, LipSyncTally& tally);

}  // namespace persona::bench
