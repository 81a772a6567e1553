#pragma once
// Speech audio in as it arrives, face states out within a latency budget: the streaming form of
// align_transcript / decode_phones followed by animation::animate (docs/speech.md "Streaming").
//
// Decoding: PocketSphinx is fed each pushed chunk and its partial best path read after it. With a
// script, the path runs through a grammar of the script's phones (one-phone words, optional silence
// between words, the next 60 words; the partial path may stop anywhere); without one, or once speech
// runs past the script's last word, free phone decoding (allphone, as decode_phones). An utterance
// ends at a pause (a silence of StreamingConfig::pause_s on the path) or at max_utterance_s, and the
// next one starts from the end of its last whole word (the audio after it is decoded again), so cost
// and memory per second stay flat over long streams; times stay on the stream's clock. The first
// second is decoded twice (the cepstral mean PocketSphinx starts from is the model's default). Phones
// before a cut are firm; the ones after are tentative and may change with later audio.
// A script word the actor does not say is skipped (at 1e-20, as offline); breaths, coughs and noise
// between words go to the optional silences (RobustScript tests: 94% of boundaries within 20 ms of
// the clean line's stream). Unlike align_transcript there are no hesitation paths, no report of
// speech outside the script and no mismatch test (a wrong script is forced onto the audio).
//
// Frames: the frame at t = k / fps is solved once, when audio to t + lookahead_s is in, with the
// coarticulation of the phones as they stand then and animate()'s per-frame solve
// (animation::FrameSequence). Against animate() on the stream's final phones, what differs is only
// what is not known yet at t + lookahead_s: phones that are revised later, the phone still being
// spoken (taken to end there: its sustain is shorter), a phone starting later whose onset reaches
// back further than the look-ahead (lip protrusion: 0.15 s), and a silence at the end of the phones
// heard so far, which is the line's end (the mouth heads to rest) until speech follows it. Given the
// same phones, the frames are animate()'s. finish() makes the rest due with the audio's true end, so
// the line's end comes to rest as offline.
//
// A new line (set_script) ends the utterance where the audio has reached and starts the next one on
// the new script's grammar; frames and times run on across it.
//
// Voice energy (AnimationConfig::voice_energy) is not applied in streaming: its scales need
// line-wide medians. Every phone is at full strength (as animate() without scales).
//
// Cost and memory: one push costs its audio's decoding (~0.03 x real time with a script, ~0.08 free,
// 10 ms pushes; docs/speech.md) and a read of the partial path; the decoder holds at most one
// utterance (max_utterance_s) of audio. alignment() keeps every phone of the stream (~10 per second
// of speech); the frame side looks at the last 2 s of them.
//
// Not thread-safe: one thread calls one stream (several streams may run on several threads).
#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "persona/core/error.h"
#include "persona/core/face_state.h"
#include "persona/tracker/animation.h"
#include "persona/tracker/phoneme_map.h"
#include "persona/tracker/phones.h"
#include "persona/tracker/speech.h"
#include "persona/tracker/phoneme_target.h"

namespace persona {

struct StreamingConfig {
  std::string script;          // the line being spoken; empty: free phone decoding
  double lookahead_s = 0.15;   // a frame at time t is produced once audio up to t + lookahead_s has been pushed
  animation::AnimationConfig animation;  // fps, weights, coarticulation (voice_energy is ignored: see above)
  // An utterance ends at a silence this long on the decoder's path ...
  double pause_s = 0.30;
  // ... or at this length; the next starts from its last whole word.
  double max_utterance_s = 10.0;
  // Solve the frames take_frames() hands out. Off for a caller that reads phoneme_target() alone (joint
  // tracking): the phones are decoded as ever and no frame is solved.
  bool solve_frames = true;
};

class AudioStream {
 public:
  // Holds its own PocketSphinx decoder, made from `speech`'s model folder and configuration; the
  // script's pronunciations come from the engine's cmudict index (read-only). Nothing else is shared:
  // the engine may decode on other threads meanwhile and may be destroyed after create() returns.
  // The stream is speaker-independent (set_speaker's profile is not applied).
  // Errors: invalid_argument (lookahead outside [0, 5] s, pause_s, max_utterance_s outside [2, 60] s,
  // animation settings animate() rejects, a script with no word to pronounce), not_found (models).
  static Result<AudioStream> create(SpeechEngine& speech, const animation::PhonemeMap& map,
                                    const StreamingConfig& config);
  AudioStream(AudioStream&&) noexcept;
  AudioStream& operator=(AudioStream&&) noexcept;
  ~AudioStream();

  // Samples in arrival order, interleaved float, any rate (8-192 kHz) and 1-8 channels; the rate and
  // channel count may not change within a stream (invalid_argument). Converted to 16 kHz mono with
  // soxr in streaming mode. Empty pushes are fine. Rejected pushes (invalid_argument for the rate or
  // channels, invalid_data for NaN or infinite samples or a size that is not whole frames) change
  // nothing. After finish(): invalid_argument. An internal error (ErrorCode::internal: PocketSphinx or
  // soxr failed) leaves the stream in an unknown state: make a new one.
  Result<void> push(std::span<const float> interleaved, int rate, int channels);
  // The frames that became due since the last call, in order: FaceState::time_s = frame / fps on the
  // stream's clock (0 = the first sample pushed), has_pose false.
  std::vector<FaceState> take_frames();
  // Joint mode: the phoneme term at `time_s` once audio to time_s + lookahead_s is in (any time
  // after finish() up to the audio's end); nullopt before that, and for times before the stream.
  std::optional<face::PhonemeTarget> phoneme_target(double time_s) const;
  // End of stream: the resampler and the decoder are flushed and everything up to the audio's end
  // becomes due (the line's end comes to rest as offline). Once; later calls do nothing.
  Result<void> finish();
  double audio_seconds() const;  // 16 kHz audio pushed so far, in seconds
  // The timed phones as they stand now (firm and tentative, contiguous from 0, SIL between), for
  // measurement; words are not given. A copy of the whole stream's phones: a display that polls wants
  // recent_phones().
  Alignment alignment() const;
  // alignment()'s phones that end within the last `seconds` of the audio pushed: a copy of those alone.
  std::vector<TimedPhone> recent_phones(double seconds) const;
  // A new line on the live stream: the audio pushed from now on follows `script` (empty: free phone
  // decoding). What was heard so far becomes firm as it stands, so a line change belongs in the
  // pause between lines. The pronunciations come from `speech`'s cmudict index, as in create().
  // Errors: invalid_argument after finish() or for a script with no word to pronounce (the stream
  // goes on with its old script; what was heard is firm either way).
  Result<void> set_script(SpeechEngine& speech, const std::string& script);

  struct Impl;

 private:
  explicit AudioStream(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace persona
