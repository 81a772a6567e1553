#pragma once
// Audio in: any file libsndfile reads (WAV, FLAC, Ogg, ...) or the audio track of a video file, any rate,
// channel count and sample type, converted to what the speech stage wants (16 kHz mono); and voice
// activity, to split long audio at pauses.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "persona/core/error.h"

namespace persona {

inline constexpr int kSpeechRate = 16000;

struct AudioClip {
  std::vector<float> samples;  // mono, kSpeechRate, nominally in [-1, 1]
  int sample_rate = kSpeechRate;
  // What the file was: its own rate, channels, format and duration (seconds on its clock).
  int source_rate = kSpeechRate;
  int source_channels = 1;
  std::string source_format;
  double source_duration = 0.0;

  double duration() const { return static_cast<double>(samples.size()) / sample_rate; }
  // Samples [begin, end) as 16-bit PCM, clipped (PocketSphinx's input type).
  std::vector<std::int16_t> to_int16(std::size_t begin = 0, std::size_t end = static_cast<std::size_t>(-1)) const;
};

// Reads and converts a file: down-mixes to mono, resamples with soxr (high quality) in blocks so that
// memory stays bounded by the output. Errors: not_found (no such file), invalid_data (empty, truncated,
// not audio, no samples).
Result<AudioClip> load_audio(const std::filesystem::path& path);

// A file's duration in seconds from its header alone (nothing decoded), with load_audio's errors for a
// file it cannot open.
Result<double> audio_file_duration(const std::filesystem::path& path);

// The first audio stream of a video file (mp4, mpg, avi, webm ...: anything libavformat opens), decoded
// with libavcodec and converted like load_audio. Its time 0 is the video stream's: a track that starts
// later is preceded by silence, one that starts earlier loses its head. Errors: not_found (no such
// file, or the file has no audio stream), invalid_data (not a media file, corrupt, nothing decodes).
Result<AudioClip> load_video_audio(const std::filesystem::path& path);

// The same conversion for samples a host already holds (interleaved, any rate).
Result<AudioClip> convert_audio(std::span<const float> interleaved, int rate, int channels);

// Writes mono samples in [-1, 1] as a 16-bit PCM WAV file.
Result<void> save_wav(const std::filesystem::path& path, std::span<const float> mono, int rate);

// A stretch of speech between pauses, in samples of the clip and in seconds on its clock.
struct Utterance {
  std::size_t begin = 0;
  std::size_t end = 0;
  double start() const { return static_cast<double>(begin) / kSpeechRate; }
  double stop() const { return static_cast<double>(end) / kSpeechRate; }
};

struct VadConfig {
  double frame_s = 0.010;
  double threshold_db = 12.0;    // speech: frame energy this far above the noise floor
  double min_speech_db = -55.0;  // ... and above this absolute level (dBFS)
  double hangover_s = 0.20;      // speech continues this long after energy drops
  double min_pause_s = 0.30;     // a shorter pause does not split
  double padding_s = 0.15;       // silence kept either side of an utterance
  double max_utterance_s = 30.0; // longer stretches are cut at their quietest frame
};

// Splits a clip at pauses. Pure silence gives no utterances. The utterances do not overlap, are in
// order, and together cover every speech frame.
std::vector<Utterance> split_at_pauses(const AudioClip& clip, const VadConfig& config = {});

// Splits a clip into consecutive pieces that cover it all (no sample lost), cut in pauses where there
// are any and never longer than max_s: what a decoder with a length limit needs.
std::vector<Utterance> split_for_decoding(const AudioClip& clip, double max_s, const VadConfig& config = {});

}  // namespace persona
