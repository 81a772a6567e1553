#pragma once
// Test speech with exact truth: flite speaks a sentence, and its Segment relation gives each phone's
// end time (CMU phones; flite's "ax" is AH, "pau" silence).
#include <string>
#include <vector>

#include "persona/tracker/audio.h"
#include "persona/tracker/phones.h"
#include "persona/tracker/speech.h"

namespace persona::test {

struct FliteSpeech {
  std::vector<float> samples;  // at `rate`, mono
  int rate = 0;
  std::vector<TimedPhone> phones;  // truth, contiguous, "SIL" for pauses
};

// voice: "kal" (8 kHz diphone) or "slt" (16 kHz unit selection).
FliteSpeech speak(const std::string& text, const std::string& voice = "slt");
AudioClip to_clip(const FliteSpeech& s);

// Phone boundary agreement between a hypothesis and the truth, by the evaluation's one scorer
// (scoring::score_phones: phones paired along the edit path, silence ignored, every reference
// boundary counted once, those of deleted phones as misses).
struct BoundaryScore {
  std::size_t boundaries = 0;
  std::size_t within = 0;  // |error| <= tolerance
  double mean_error = 0;   // seconds, over boundaries with a paired phone
  double mean_signed = 0;  // hypothesis minus truth: a systematic offset shows here
  std::size_t ref_phones = 0, errors = 0;  // for the phone error rate
  double share() const { return boundaries ? double(within) / double(boundaries) : 0.0; }
  double per() const { return ref_phones ? double(errors) / double(ref_phones) : 1.0; }
};
BoundaryScore score_boundaries(const std::vector<TimedPhone>& ref, const std::vector<TimedPhone>& hyp, double tol);

// One engine with the default configuration for a test program (debug logging with
// $PERSONA_TEST_DEBUG).
SpeechEngine& default_engine();

}  // namespace persona::test
