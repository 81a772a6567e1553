#pragma once
// A dialogue library in one process: a manifest of voice lines (audio, script, id) in; per line the
// alignment and the animation `persona animate` would write, and a report of what each line gave.
// Models are loaded once per worker and decoders reused; one broken line never stops the batch.
//
// Manifest: UTF-8 text, one line per voice line, `audio<TAB>script[<TAB>id]`; blank lines and lines
// starting with '#' are skipped; a relative audio path is taken from the manifest's folder; the id
// (default: the audio file's name without its extension) names the outputs and must be unique.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "persona/core/error.h"
#include "persona/core/face_state.h"
#include "persona/tracker/speech.h"

namespace persona::batch {

struct ManifestLine {
  std::size_t line = 0;             // 1-based, in the manifest file
  std::filesystem::path audio;      // resolved against the manifest's folder
  std::string script;
  std::string id;
  std::string problem;              // why the line cannot be processed (empty: it can)
};

struct Manifest {
  std::filesystem::path file;
  std::vector<ManifestLine> lines;  // every voice line, those with a problem included (they are reported)
};

// Errors: not_found (no such file), invalid_data (not a readable text file, or no voice lines). A line
// with too many fields, an empty script or audio path, text that is not UTF-8 or a duplicate id is
// kept with its `problem` set.
Result<Manifest> read_manifest(const std::filesystem::path& file);
Result<Manifest> parse_manifest(std::string_view text, const std::filesystem::path& file);

// Shard K of N (1 <= K <= N) of a manifest: "K/N".
struct Shard {
  std::size_t index = 1, count = 1;
};
Result<Shard> parse_shard(std::string_view text);
// The indices (into `lines`) of `shard`'s part, balanced by duration: the lines sorted by duration
// (longest first, then by id) and each given to the shard with the least total so far. The same ids
// and durations give the same parts in any manifest order. `durations` has one entry per line.
std::vector<std::size_t> shard_lines(const std::vector<ManifestLine>& lines, const std::vector<double>& durations,
                                     const Shard& shard);

struct BatchConfig {
  std::filesystem::path out_dir;
  unsigned jobs = 0;                 // worker threads, each with its own speech engine; 0: one per core
  std::string mode = "transcript";   // transcript (the manifest's scripts) or recognize (scripts ignored)
  double fps = 30.0;
  // The animation's file, <id>.<frames_extension>, written by `write_frames` into a temporary file that
  // then takes its place. None: animate's JSON (animation_io.h). The CLI's --format gives its formats here.
  std::string frames_extension = "json";
  std::function<Result<void>(const std::filesystem::path& file, const std::vector<FaceState>& frames, double fps)>
      write_frames;
  // Skip lines whose outputs exist, are newer than their audio and were made from the same script
  // and mode (the alignment file records them under "batch").
  bool resume = false;
  std::filesystem::path phoneme_map; // empty: the packaged table
  SpeechConfig speech;               // `threads` is set to 1 per worker
};

enum class LineStatus { ok, skipped, script_mismatch, error };
const char* to_string(LineStatus status);

struct LineResult {
  std::size_t line = 0;
  std::string id;
  std::string audio;
  LineStatus status = LineStatus::error;
  std::string message;               // the error, or what the alignment warned about
  double audio_s = 0;                // the audio's duration
  double seconds = 0;                // wall time spent on the line
  std::vector<std::string> outputs;  // files written (or found complete, when skipped)
  // Transcript mode, where the script was aligned: where the actor parted from it. The script's words
  // not found in the audio, and speech heard outside the script (its times and the words heard).
  std::vector<std::string> words_not_in_audio;
  std::vector<UnscriptedSpeech> unscripted;
};

struct BatchReport {
  std::string manifest;
  std::string shard = "1/1";
  std::vector<LineResult> lines;     // in manifest order
  double wall_s = 0;                 // the whole run, start-up included
  double startup_s = 0;              // loading the models, once per worker (the slowest worker's)
  unsigned jobs = 1;
  bool all_ok() const;               // every line ok or skipped as complete
};

// Runs the lines `selected` (indices into manifest.lines) on config.jobs workers; `progress` (may be
// empty) is called after each line with the number done. Errors only for what stops the whole batch:
// an output folder that cannot be made or written, a missing phoneme map or speech model. Each line's
// outputs are written to a temporary file and renamed, so a killed run never leaves a half-written one.
Result<BatchReport> run_batch(const Manifest& manifest, const std::vector<std::size_t>& selected,
                              const BatchConfig& config,
                              const std::function<void(std::size_t done, std::size_t total)>& progress = {});

// {"manifest", "shard", "jobs", "wall_s", "startup_s", "audio_s", "counts": {status: n},
//  "lines": [{"line", "id", "audio", "status", "message", "audio_s", "seconds", "outputs",
//             "words_not_in_audio": [word], "unscripted": [{"start", "end", "heard"}]}]}
nlohmann::json report_to_json(const BatchReport& report);
Result<BatchReport> report_from_json(const nlohmann::json& j, std::string_view source);
Result<BatchReport> read_report(const std::filesystem::path& file);
// Writes the report as JSON (atomically).
Result<void> write_report(const BatchReport& report, const std::filesystem::path& file);
// The reports of the shards of one manifest as one: lines in manifest order; invalid_data when a line
// appears in two reports (a line done twice) or the reports are of different manifests.
Result<BatchReport> merge_reports(const std::vector<BatchReport>& reports);
// A summary table (Markdown): the counts per status, the failures with their messages, speeds, and
// the lines that part from their scripts (words not in the audio, speech outside the script).
std::string summary_table(const BatchReport& report);

// Writes `bytes` to `file` through a temporary file in the same folder and a rename.
Result<void> write_atomically(const std::filesystem::path& file, std::string_view bytes);
// The same with any writer: `write` fills the temporary file it is given (removed if it fails).
Result<void> replace_atomically(const std::filesystem::path& file,
                                const std::function<Result<void>(const std::filesystem::path&)>& write);

}  // namespace persona::batch
