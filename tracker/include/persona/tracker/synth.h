#pragma once
// Synthetic speech with exact phone times: flite speaks a sentence and its Segment relation gives
// each phone's end time (CMU phone set; "pau" -> SIL, "ax" -> AH). Optional white noise at a set SNR.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "persona/core/error.h"
#include "persona/tracker/phones.h"

namespace persona::synth {

struct SynthUtterance {
  std::string text;
  std::string voice;
  std::vector<float> samples;  // mono, in [-1, 1]
  int sample_rate = 16000;
  std::vector<TimedPhone> phones;  // the truth: contiguous, SIL for pauses
  double duration() const { return static_cast<double>(samples.size()) / sample_rate; }
};

// The voices linked in: "kal" (cmu_us_kal, diphone, 8 kHz: narrowband once resampled), "kal16" (the
// same diphone voice at 16 kHz), "slt", "rms" and "awb" (cmu_us_*, cluster units, 16 kHz).
std::vector<std::string> voice_names();

// Speaks `text` with `voice`, resampled to `sample_rate`. Errors: unknown voice, flite failure.
Result<SynthUtterance> synthesize(std::string_view text, std::string_view voice, int sample_rate = 16000);

// Adds white Gaussian noise so that speech power / noise power = snr_db; speech power is measured over
// the non-silent phones. Deterministic for a seed.
void add_noise(SynthUtterance& u, double snr_db, std::uint32_t seed);

// Sentences from a text file: one per line, '#' comments and blank lines skipped.
Result<std::vector<std::string>> read_sentences(const std::string& path);

}  // namespace persona::synth
