#pragma once
// The 39 CMU phones (cmudict, stress removed) plus silence, and timed words and phones: what the
// speech stage hands to the animation stage.
#include <array>
#include <cstddef>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace persona {

inline constexpr std::size_t kNumPhones = 39;

// In cmudict's order. Index kNumPhones is silence ("SIL").
inline constexpr std::array<std::string_view, kNumPhones> kPhoneNames = {
    "AA", "AE", "AH", "AO", "AW", "AY", "B",  "CH", "D",  "DH", "EH", "ER", "EY",
    "F",  "G",  "HH", "IH", "IY", "JH", "K",  "L",  "M",  "N",  "NG", "OW", "OY",
    "P",  "R",  "S",  "SH", "T",  "TH", "UH", "UW", "V",  "W",  "Y",  "Z",  "ZH"};
inline constexpr std::size_t kSilence = kNumPhones;

// Upper-case CMU phone (stress digits allowed and ignored) -> index; "SIL"/"sil" -> kSilence.
std::optional<std::size_t> phone_index(std::string_view phone);

// The 15 vowels (a syllable's nucleus) of kPhoneNames, by name without stress.
inline bool is_vowel(std::string_view phone) {
  for (std::string_view v : {"AA", "AE", "AH", "AO", "AW", "AY", "EH", "ER", "EY", "IH", "IY", "OW", "OY", "UH", "UW"})
    if (phone == v) return true;
  return false;
}

struct TimedWord {
  std::string word;
  double start = 0.0;  // seconds, on the input's clock
  double end = 0.0;
  double confidence = 1.0;  // posterior in [0, 1]; 1 for a known transcript
  // Known-script mode: whether the word was found in the audio. A script word the speaker skipped
  // (or changed) is false, with start == end where it would have been.
  bool in_audio = true;
};

// Known-script mode: speech the script does not hold (an added or changed word, a hesitation),
// with the words recognition heard over it.
struct UnscriptedSpeech {
  double start = 0.0;  // seconds
  double end = 0.0;
  std::string heard;  // words, space separated
};

struct TimedPhone {
  std::string phone;   // CMU phone, upper case, no stress; "SIL" for silence
  double start = 0.0;  // seconds
  double end = 0.0;
};

struct Alignment {
  std::vector<TimedWord> words;
  std::vector<TimedPhone> phones;  // contiguous, covering the audio
  // Known-script mode only (else empty / unset): speech outside the script, and whether the script
  // was aligned at all (false: it did not match and the result is recognition's).
  std::vector<UnscriptedSpeech> unscripted;
  std::optional<bool> script_matched;
};

}  // namespace persona
