#pragma once
// The audio path's last stage: timed phones -> coarticulated phone vectors p^t -> FACS unit
// coefficients per output frame, the minimisers of the paper's energy without the landmark term,
//   w_p ||b - M p^t||^2 + w_s ||b - b^{t-1}||^2   over b in [0, 1]^46 (+ tongue_out),
// with M the phone-to-units matrix (phoneme_map.h). The model and its constants: docs/animation.md.
#include <array>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include "persona/core/error.h"
#include "persona/core/face_state.h"
#include "persona/tracker/phoneme_map.h"
#include "persona/tracker/phones.h"
#include "persona/tracker/voice_energy.h"

namespace persona::animation {

// Coarticulation is computed separately for three articulators, so that a phone can leave one of them
// to its neighbours (tongue-only phones keep the jaw partly, the lips hardly at all).
enum class Articulator : std::size_t { lips, jaw, tongue };
inline constexpr std::size_t kNumArticulators = 3;
// Which articulator drives channel c (jaw* units -> jaw, tongue_out -> tongue, everything else -> lips).
Articulator articulator_of(std::size_t channel);

struct CoarticulationConfig {
  // Envelope of one phone (JALI, Edwards et al. 2016): rises before the sound, holds, decays after.
  double onset_s = 0.120;             // rise starts this long before the phone
  double onset_protrusion_s = 0.150;  // ... for lip-heavy phones (UW OW OY W SH ZH JH CH)
  double sustain_fraction = 0.75;     // full weight up to this fraction of the phone
  double decay_s = 0.120;             // then falls to 0 over this
  double decay_protrusion_s = 0.150;  // ... for lip-heavy phones
  // Dominance of phones whose sound is made behind the lips (L N T D G K NG): lips follow neighbours.
  double tongue_only_lip_dominance = 0.15;
  double tongue_only_jaw_dominance = 0.6;
  // HH takes the following vowel's mouth.
  double glottal_lip_dominance = 0.1;
  double glottal_jaw_dominance = 0.3;
  // Bilabials (P B M) and labiodentals (F V) reach their shape: their lip and jaw weight is 1 from the
  // phone's start to its end, rising over this long before it (the lips are shut when the sound stops).
  double closure_ramp_s = 0.020;
  // Pauses (Rhubarb Lip Sync): shorter than hold_s keep the previous shape, shorter than relax_s relax
  // half-way to rest, longer ones go to rest.
  double hold_s = 0.120;
  double relax_s = 0.350;
  double relax_dominance = 0.5;
  // The line's end: its final silence owns the lips and jaw (PhoneWeights::rest), so that the mouth is
  // at rest this long after the last phone, or half-way through a shorter final silence. A clip then
  // ends where the next one (or the game's idle pose) starts, even when the recording stops 100 ms
  // after the last word.
  double line_end_rest_s = 0.120;
};

struct AnimationConfig {
  double fps = 30.0;
  double w_phoneme = 15.0;  // paper Sec. 4.3
  double w_smooth = 10.0;
  // While a closure phone holds the lips and jaw (PhoneWeights::closure), their phoneme term weighs this
  // many times w_phoneme: the closure is reached within a frame, not only approached (a 60 ms B is two
  // frames at 30 fps; the plain weights reach 1 - 0.4^2 = 84% of it).
  double closure_weight = 10.0;
  CoarticulationConfig coarticulation;
  // When the audio is at hand (animate_speech), its energy scales each syllable's jaw and lip action.
  bool voice_energy = true;
  VoiceEnergyConfig energy;
};

// p^t: one phone vector per articulator, each non-negative and summing to 1 (column kSilence = rest).
struct PhoneWeights {
  std::array<std::array<double, kNumPhoneColumns>, kNumArticulators> w{};
  double closure = 0.0;  // in [0, 1]: how much a closure phone (P B M F V) owns the lips and jaw now
  double rest = 0.0;     // in [0, 1]: how much the line's final silence owns them (line_end_rest_s)
  // The voice's energy (voice_energy.h): how strongly each phone column of w is articulated on the lips
  // and the jaw now (the mean scale of the phone's segments, weighted as w is); the tongue is not scaled.
  std::array<std::array<double, kNumPhoneColumns>, 2> scale{};  // [Articulator::lips or jaw][column]
  const std::array<double, kNumPhoneColumns>& operator[](Articulator a) const {
    return w[static_cast<std::size_t>(a)];
  }
};

// Evaluates p^t for an alignment at any time.
class Coarticulator {
 public:
  // `scales`: one per alignment phone (measure_voice_energy), or none (every phone at full strength).
  // Closure phones keep full strength: the lips meet however softly a B is said. `end_s`: where the
  // output ends (the audio's length); phones are cut there, so that an alignment that runs past the
  // audio still brings the mouth to rest by its end.
  // Errors: unknown phone names, non-finite or negative-length times (ErrorCode::invalid_data); scales
  // of another count than the phones, or negative or non-finite (invalid_argument).
  static Result<Coarticulator> create(const Alignment& alignment, const CoarticulationConfig& config = {},
                                      std::span<const ArticulationScale> scales = {},
                                      double end_s = std::numeric_limits<double>::infinity());
  PhoneWeights weights(double time_s) const;

 private:
  struct Segment {
    std::size_t phone = kSilence;
    double start = 0, end = 0;
    double rise_start = 0, full_start = 0, full_end = 0, fall_end = 0;  // trapezoid envelope
    std::array<double, kNumArticulators> dominance{1, 1, 1};
    bool closure = false;  // P B M F V
    bool line_end = false;  // the final silence (CoarticulationConfig::line_end_rest_s)
    ArticulationScale scale;
  };
  std::vector<Segment> segments_;
  CoarticulationConfig config_;
};

// The phoneme term's target M p^t, each channel through its articulator's phone vector, each phone's
// column scaled by its articulation strength (PhoneWeights::scale), at most 1.
ChannelVector phoneme_target(const PhonemeMap& map, const PhoneWeights& p);

// The phoneme term's weight on the lip and jaw channels while a closure phone holds them to `closure`
// (PhoneWeights::closure): w_p (1 + (closure_weight - 1) closure). The animation stage and the face
// tracker's phoneme term both weigh by it.
double closure_phoneme_weight(double w_phoneme, double closure_weight, double closure);

// The phoneme and smoothness terms of one frame's energy, sum_c w_c (b_c - (M p^t)_c)^2 + w_s ||b - b^{t-1}||^2
// with w_c = w_p (1 + (closure_weight - 1) closure) on the lip and jaw channels and w_p on the tongue,
// added to a quadratic model 0.5 b^T H b - g^T b (+ const): H += 2 diag(w_c + w_s), g += 2 (w_c target_c +
// w_s prev_c), over the first H.rows() channels (46 units, or 47 with tongue_out). The joint tracker adds
// its landmark term's Gauss-Newton model to the same H and g and calls solve_box_qp.
// Errors: H not square, g of another size, more rows than channels, closure outside [0, 1].
Result<void> add_audio_terms(const ChannelVector& target, const ChannelVector& prev, const AnimationConfig& config,
                             Eigen::MatrixXd& H, Eigen::VectorXd& g, double closure = 0.0);

// animate()'s per-frame solve, one frame at a time and in order: frame k at k / fps from the phone
// vector at that time, the face at rest before frame 0. For a caller that learns the phones as it goes
// (streaming, tracker/speech) and solves each frame with the coarticulation as it stands when the
// frame is due. `map` must outlive the sequence.
class FrameSequence {
 public:
  // Errors: invalid_argument for fps, weights or closure_weight out of animate()'s ranges.
  static Result<FrameSequence> create(const PhonemeMap& map, const AnimationConfig& config);
  // The next frame (time_s = frames() / fps, has_pose false). Errors: the solver's.
  Result<FaceState> next(const Coarticulator& coarticulator);
  std::size_t frames() const { return next_; }  // frames made so far
  double next_time() const { return static_cast<double>(next_) / config_.fps; }
  double fps() const { return config_.fps; }

 private:
  FrameSequence(const PhonemeMap& map, const AnimationConfig& config);
  const PhonemeMap* map_;
  AnimationConfig config_;
  ChannelVector prev_ = ChannelVector::Zero();
  Eigen::MatrixXd H_;
  Eigen::VectorXd g_, lo_, hi_;
  std::size_t next_ = 0;
};

// One FaceState per output frame at time k / fps, k = 0 .. ceil(duration_s * fps) - 1 (at least one
// frame). duration_s < 0: the alignment's end. The face starts at rest; has_pose is false. `scales`:
// the voice's energy per phone (measure_voice_energy; Coarticulator::create), or none.
Result<std::vector<FaceState>> animate(const Alignment& alignment, const PhonemeMap& map,
                                       const AnimationConfig& config = {}, double duration_s = -1.0,
                                       std::span<const ArticulationScale> scales = {});

// animate() on the audio the alignment was made from (`mono` at `rate` Hz), with the voice's energy
// measured from it when config.voice_energy is set. duration_s < 0: the audio's length. Errors:
// animate's and measure_voice_energy's.
Result<std::vector<FaceState>> animate_speech(const Alignment& alignment, const PhonemeMap& map,
                                              const AnimationConfig& config, std::span<const float> mono, int rate,
                                              double duration_s = -1.0);

}  // namespace persona::animation
