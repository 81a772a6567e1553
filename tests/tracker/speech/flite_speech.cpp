#include "flite_speech.h"

#include <cstdlib>
#include <stdexcept>

#include "persona/core/log.h"

#include "persona/tracker/phone_scoring.h"
#include "persona/tracker/synth.h"

namespace persona::test {

FliteSpeech speak(const std::string& text, const std::string& voice) {
  // At the voice's own rate (kal speaks at 8 kHz, slt at 16 kHz), so the loader's resampling is tested.
  auto u = synth::synthesize(text, voice == "kal" ? "kal" : "slt", voice == "kal" ? 8000 : 16000);
  if (!u) throw std::runtime_error(u.error().describe());
  return FliteSpeech{std::move(u->samples), u->sample_rate, std::move(u->phones)};
}

AudioClip to_clip(const FliteSpeech& s) {
  auto c = convert_audio(s.samples, s.rate, 1);
  if (!c) throw std::runtime_error(c.error().describe());
  return std::move(c.value());
}

BoundaryScore score_boundaries(const std::vector<TimedPhone>& ref, const std::vector<TimedPhone>& hyp, double tol) {
  const scoring::PhoneScore s = scoring::score_phones(ref, hyp, tol);
  return BoundaryScore{s.boundaries, s.boundaries_within, s.mean_abs_error(), s.mean_signed_error(), s.ref_phones, s.errors};
}

SpeechEngine& default_engine() {
  static SpeechEngine e = [] {
    if (std::getenv("PERSONA_TEST_DEBUG")) set_log_level(LogLevel::debug);
    auto r = SpeechEngine::create();
    if (!r) throw Exception(r.error());
    return std::move(r.value());
  }();
  return e;
}

}  // namespace persona::test
