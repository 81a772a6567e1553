#pragma once
// Speech -> timed words and phones (persona::Alignment), with PocketSphinx (en-us acoustic model,
// trigram LM, cmudict) and flite's lexicon + letter-to-sound rules for words cmudict lacks.
//
// Three modes:
//   recognize        unknown speech: word recognition (LM), then phone alignment of the words
//   align_transcript a known script: the script's phones force-aligned to the audio (most exact)
//   decode_phones    free phone decoding with the phone LM (a weak baseline)
// Long audio is split at pauses and decoded in parallel, one decoder per thread; all times are
// seconds on the input's clock.
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "persona/core/error.h"
#include "persona/tracker/audio.h"
#include "persona/tracker/phones.h"

namespace persona {

struct SpeechConfig {
  // PocketSphinx en-us folder (holding en-us/, en-us.lm.bin, en-us-phone.lm.bin, cmudict-en-us.dict).
  // Empty: $PERSONA_POCKETSPHINX_MODEL_DIR, else the folder configured at build time.
  std::filesystem::path model_dir;
  unsigned threads = 0;           // decoding threads; 0: one per core
  // Long audio is cut at pauses into pieces at most this long. Transcript mode on longer audio runs its
  // word grammar in windows of at most 20 s (or this, when shorter) and cuts the script at pauses
  // between its words.
  double max_utterance_s = 30.0;
  // Recognition settings, chosen by measurement (docs/speech.md).
  double lm_weight = 8.0;
  double beam = 1e-70;
  double wbeam = 1e-50;
  double word_insertion_penalty = 0.5;  // -wip
  bool bestpath = true;
  double bestpath_lm_weight = 12.0;  // -bestpathlw: LM weight of the lattice best path
  bool fwdflat = false;              // -fwdflat: the flat-lexicon pass (slower, and no better here)
  int max_hmm_per_frame = 10000;     // -maxhmmpf: bounds the cost of hard frames
  int gaussians_per_frame = 8;       // -topn
  // Speed: word exits kept per frame (-maxwpf) and the phone-loop lookahead's beams (-pl_beam,
  // -pl_pbeam; PocketSphinx's default 1e-10). Together 0.58-0.80 of the decoding time on speech-dev,
  // the same 167 word errors (one file of 38 heard otherwise), docs/speech.md.
  int max_words_per_frame = 20;
  double phone_loop_beam = 1e-5;
  // Added to every decoded time: a boundary between two 10 ms frames lies a few ms after the frame
  // edge PocketSphinx reports (its 25.6 ms windows are centred 12.8 ms into a frame). Measured.
  double boundary_offset_s = 0.005;
  // Further PocketSphinx arguments ("-name", "value", ...) for the aligning and the recognising
  // decoders: for experiments; the defaults above are the measured choice.
  std::vector<std::string> aligner_args;
  std::vector<std::string> recognizer_args;
  // Transcript mode: use PocketSphinx's internal state alignment when its layout check passes.
  bool internal_alignment = true;
  // Transcript mode: a word's pronunciation is chosen, by the audio, among cmudict's variants; with
  // this, also flite's lexicon entry when it differs from all of them. Off: on 110 sentences x 2
  // flite voices (docs/speech_eval.md) it changed the boundaries by nothing (slt 87.4%, kal16 84.8%
  // either way) and the PER by 0-0.1 points, and flite's lexicon is what spoke that speech.
  bool flite_variants = false;
  // A script whose alignment scores this much worse per frame than free phone decoding does not
  // match the audio (log base 1.0001 units / frame; docs/speech.md).
  double mismatch_per_frame = 15.0;
  // The free phone decoding pass behind that test runs only for scripts whose grammar path scores
  // below this per frame: free phone decoding was never seen above -13.8 per frame, so a script
  // scoring better cannot be 15 worse; wrong scripts score below -36 (docs/speech.md).
  double reference_below_per_frame = -25.0;
  // ... or whose phones leave more than this share of the loud (speech) frames as silence (or as
  // speech outside the script: breaths and noises do not count).
  double max_unaligned_speech = 0.35;
  // ... or of whose words fewer than this share were found in the audio (the rest skipped).
  double min_words_found = 0.5;
};

// What align_transcript did and found.
struct AlignReport {
  std::string route;               // "state-alignment", "phone-grammar" or "recognition"
  bool script_mismatch = false;    // the script does not fit the audio
  bool used_recognition = false;   // so the result came from recognition instead
  double score_per_frame = 0;      // the script grammar's path score per frame
  // Free phone decoding ran: for scores below reference_below_per_frame, and for a path the word
  // grammar found only with wider beams.
  bool reference_scored = false;
  double score_gap_per_frame = 0;  // alignment vs free phone decoding, per frame (>= 0 is worse); 0 unless scored
  double unaligned_speech = 0;     // share of loud frames the script's phones leave as silence
  double words_found = 1;          // share of the script's words found in the audio
  // The script fitted only with the acoustic model adapted to the line's own voice (a voice the
  // model scores badly throughout, such as a creaky one; docs/speech.md).
  bool adapted_to_line = false;
  std::vector<std::string> lts_words;  // words pronounced by letter-to-sound rules
  std::vector<std::string> warnings;   // everything also logged as a warning
};

// One speaker's adaptation of the acoustic model: one MLLR transform of the means (and a scale of
// the variances) per feature stream, learned from that speaker's lines with known scripts.
struct SpeakerProfile {
  std::string transform;  // PocketSphinx's MLLR text format
  double frames = 0;      // aligned speech frames (10 ms) it was learned from
  std::size_t lines = 0;  // lines whose scripts fitted their audio and were used
};

// A profile as JSON ({"format": "persona-speaker-profile", "version": 1, "lines", "frames", "mllr"}).
Result<void> save_speaker_profile(const SpeakerProfile& profile, const std::filesystem::path& file);
// Errors: missing file (not_found), not such a JSON (invalid_data, saying what and where).
Result<SpeakerProfile> load_speaker_profile(const std::filesystem::path& file);

class SpeechEngine {
 public:
  static Result<SpeechEngine> create(SpeechConfig config = {});
  SpeechEngine(SpeechEngine&&) noexcept;
  SpeechEngine& operator=(SpeechEngine&&) noexcept;
  ~SpeechEngine();

  Result<Alignment> recognize(const AudioClip& clip);
  // Loads the recogniser (the trigram LM and all of cmudict, most of a second) now rather than in
  // the first call that needs it: what a host that will recognise pays at start-up.
  Result<void> prepare_recognition();
  Result<Alignment> align_transcript(const AudioClip& clip, std::string_view text, AlignReport* report = nullptr);
  Result<Alignment> decode_phones(const AudioClip& clip);

  // Learns a speaker profile from clips of one speaker (each at most max_utterance_s) and their
  // scripts: each line is aligned to its script, and the Gaussians of the aligned states give the
  // transform. Lines whose script does not fit are skipped with a warning; an error when none fits.
  Result<SpeakerProfile> learn_speaker(const std::vector<AudioClip>& clips, const std::vector<std::string>& scripts);
  // Every later call decodes with `profile`'s adapted model; nullopt: the speaker-independent one.
  Result<void> set_speaker(const std::optional<SpeakerProfile>& profile);

  // Whether the internal state alignment passed its layout check (else the public grammar route is used).
  bool internal_alignment_available() const;
  const SpeechConfig& config() const;

  struct Impl;

 private:
  friend class AudioStream;  // makes its own decoder from the engine's models (streaming.h)
  explicit SpeechEngine(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Text normalisation for the known-script mode: lower case, punctuation dropped, numbers spelled
// out ("42" -> "forty two", "1984" -> "nineteen eighty four", "3rd" -> "third"), curly apostrophes
// straightened (contractions stay words: "don't"), hyphenated words split, accented Latin letters
// transliterated; other non-ASCII characters are dropped with a warning added to `warnings`.
std::vector<std::string> normalize_text(std::string_view text, std::vector<std::string>* warnings = nullptr);

// What recognition heard in one piece of a long clip: its words, and where its speech starts and
// ends (seconds from the piece's start).
struct HeardPiece {
  std::vector<TimedWord> words;
  double speech_start = 0.0;
  double speech_end = 0.0;
};

// A long script over audio cut into pieces: which words each piece holds. Words heard exactly
// (matched along the minimum edit path) anchor their piece; the words between two anchors are dealt
// out over the speech between them in proportion to its length. Returns the index of the first
// script word of every piece, then script.size(); piece k holds [first[k], first[k + 1]).
std::vector<std::size_t> split_script(const std::vector<std::string>& script, const std::vector<HeardPiece>& heard);

// A word's pronunciation in CMU phones (upper case, no stress).
struct Pronunciation {
  std::vector<std::string> phones;
  bool from_lts = false;  // not in cmudict: flite's lexicon / letter-to-sound rules
};

// cmudict (first pronunciation) with flite's lexicon + LTS rules as the fallback.
class Lexicon {
 public:
  static Result<Lexicon> load(const std::filesystem::path& cmudict);
  // Empty phones for a word with no letters.
  Pronunciation pronounce(std::string_view word) const;
  bool contains(std::string_view word) const;
  std::size_t size() const;
  struct Words;

 private:
  std::shared_ptr<const Words> words_;
};

// flite's lexicon + letter-to-sound rules, mapped to CMU phones.
std::vector<std::string> flite_pronounce(std::string_view word);
// flite's letter-to-sound rules alone (no lexicon), mapped to CMU phones: what a word that no
// lexicon knows is given.
std::vector<std::string> letter_to_sound(std::string_view word);

// The model folder in use (see SpeechConfig::model_dir).
std::filesystem::path default_model_dir();

}  // namespace persona
