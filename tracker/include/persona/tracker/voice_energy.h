#pragma once
// The voice's energy drives the jaw and the lips (JALI's JA and LI, Edwards et al. 2016): per syllable,
// how loud and how high it is said scales the jaw and lip action of its phones, so that stressed, loud
// syllables open wider, mumbled ones barely move, and a whispered line looks unlike a shouted one.
// Measured from the audio against the line's own alignment; the animation stage applies the scales
// (Coarticulator::create, animate). Model and figures: docs/animation.md, docs/lip_sync.md.
#include <span>
#include <vector>

#include "persona/core/error.h"
#include "persona/tracker/phones.h"

namespace persona::animation {

struct VoiceEnergyConfig {
  // A syllable's loudness (the energy of its vowel, dB) against the line's median syllable: each dB
  // above scales the jaw and lip action by this much (below: down).
  double jaw_per_db = 0.035;
  double lips_per_db = 0.015;
  // Its pitch (the vowel's median F0) against the line's median voiced F0, per semitone.
  double jaw_per_semitone = 0.015;
  double lips_per_semitone = 0.005;
  // The line as a whole: its median syllable level against a nominal speaking level, so that a
  // shouted line opens wider than a whispered one. Only this far either side counts (a recording's
  // gain is not the voice's effort).
  double nominal_db = -18.0;  // dBFS
  double line_range_db = 18.0;
  double line_jaw_per_db = 0.02;
  double line_lips_per_db = 0.01;
  // A vowel without voicing (whispered) moves this much less.
  double unvoiced_scale = 0.8;
  double min_scale = 0.35;
  double max_scale = 1.6;
  // Pitch search: 40 ms windows every 10 ms, normalised autocorrelation above voicing_threshold.
  double min_f0_hz = 60.0;
  double max_f0_hz = 400.0;
  double voicing_threshold = 0.5;
};

// How strongly a phone is articulated: multiplies its column of M on the jaw and on the lip channels.
struct ArticulationScale {
  double jaw = 1.0;
  double lips = 1.0;
};

// What the measurement saw, per vowel of the line.
struct SyllableEnergy {
  std::size_t phone = 0;  // index into the alignment's phones
  double level_db = 0.0;  // the vowel's energy, dBFS
  double f0_hz = 0.0;     // 0: unvoiced
  ArticulationScale scale;
};

struct VoiceEnergy {
  std::vector<ArticulationScale> phones;  // one per alignment phone, in its order (silence: 1, 1)
  std::vector<SyllableEnergy> syllables;
  double line_db = 0.0;  // the median syllable level
  double line_f0_hz = 0.0;
};

// Each phone takes the scale of its syllable: the vowel of its word nearest to it in time (a phone
// outside words, or in a word without a vowel, the nearest vowel within 0.3 s; else the line's own).
// `mono` at `rate` Hz is the audio the alignment's times refer to. Errors (invalid_argument): rate not
// in [8000, 192000], a non-finite sample, a config value out of range.
Result<VoiceEnergy> measure_voice_energy(std::span<const float> mono, int rate, const Alignment& alignment,
                                         const VoiceEnergyConfig& config = {});

}  // namespace persona::animation
