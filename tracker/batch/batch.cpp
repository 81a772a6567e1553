// Batch processing of a dialogue library (batch.h): the manifest, shards, the workers and the report.
#include "persona/tracker/batch.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <numeric>
#include <optional>
#include <sstream>
#include <thread>

#include <unistd.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "persona/core/log.h"
#include "persona/tracker/animation.h"
#include "persona/tracker/animation_io.h"
#include "persona/tracker/audio.h"
#include "persona/tracker/phoneme_map.h"

namespace persona::batch {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

bool valid_utf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (n == 0 || i + n > s.size() || (n == 2 && c < 0xC2)) return false;
    for (std::size_t k = 1; k < n; ++k)
      if ((static_cast<unsigned char>(s[i + k]) >> 6) != 0x2) return false;
    i += n;
  }
  return true;
}

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return std::string(s.substr(b, e - b + 1));
}

std::vector<std::string_view> split_tabs(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const auto tab = line.find('\t', start);
    out.push_back(line.substr(start, tab == std::string_view::npos ? std::string_view::npos : tab - start));
    if (tab == std::string_view::npos) break;
    start = tab + 1;
  }
  return out;
}

// Whether `output` exists and was written after `input` changed.
bool newer(const fs::path& output, const fs::path& input) {
  std::error_code ec;
  const auto written = fs::last_write_time(output, ec);
  if (ec) return false;
  const auto changed = fs::last_write_time(input, ec);
  return !ec && changed <= written;
}

// The batch fields of a line's alignment file: what it was made from, so that --resume can tell
// whether the manifest's line still says the same (editing one line of a manifest re-runs that line).
struct Provenance {
  std::string script, mode, status;
};

std::optional<Provenance> read_provenance(const fs::path& alignment_file) {
  std::ifstream in(alignment_file, std::ios::binary);
  if (!in) return std::nullopt;
  try {
    const auto j = nlohmann::json::parse(in);
    const auto& b = j.at("batch");
    return Provenance{b.at("script").get<std::string>(), b.at("mode").get<std::string>(), b.at("status").get<std::string>()};
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

constexpr const char* kStatusNames[] = {"ok", "skipped", "script_mismatch", "error"};
constexpr const char* kMismatch = "the script does not match the audio; the phones come from recognition";

}  // namespace

const char* to_string(LineStatus status) { return kStatusNames[static_cast<std::size_t>(status)]; }

bool BatchReport::all_ok() const {
  return std::all_of(lines.begin(), lines.end(), [](const LineResult& l) {
    return l.status == LineStatus::ok || l.status == LineStatus::skipped;
  });
}

Result<Manifest> parse_manifest(std::string_view text, const fs::path& file) {
  Manifest m;
  m.file = file;
  const fs::path base = file.parent_path();
  std::map<std::string, std::size_t> first_line_of;
  std::size_t number = 0, start = 0;
  while (start <= text.size()) {
    const auto end = text.find('\n', start);
    std::string_view raw = text.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start);
    start = end == std::string_view::npos ? text.size() + 1 : end + 1;
    ++number;
    if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);
    if (number == 1 && raw.substr(0, 3) == "\xEF\xBB\xBF") raw.remove_prefix(3);  // a byte-order mark
    if (trim(raw).empty() || raw.front() == '#') continue;
    ManifestLine line;
    line.line = number;
    const auto fields = split_tabs(raw);
    if (!valid_utf8(raw)) {
      line.problem = "the line is not UTF-8 text";
    } else if (fields.size() > 3) {
      line.problem = fmt::format("{} tab-separated fields; a line is audio<TAB>script<TAB>optional id", fields.size());
    }
    const std::string audio = trim(fields[0]);
    line.script = fields.size() > 1 ? trim(fields[1]) : std::string();
    if (!audio.empty()) line.audio = fs::path(audio).is_absolute() ? fs::path(audio) : base / audio;
    line.id = fields.size() > 2 && !trim(fields[2]).empty() ? trim(fields[2]) : fs::path(audio).stem().string();
    if (line.problem.empty() && audio.empty()) line.problem = "no audio file named";
    if (line.problem.empty() && (line.id == "." || line.id == ".." || line.id.find_first_of("/\\") != std::string::npos))
      line.problem = "the id '" + line.id + "' cannot name a file";
    if (line.problem.empty()) {
      const auto [it, inserted] = first_line_of.emplace(line.id, number);
      if (!inserted) line.problem = fmt::format("the id '{}' is already used on line {}", line.id, it->second);
    }
    m.lines.push_back(std::move(line));
  }
  if (m.lines.empty()) return Error{ErrorCode::invalid_data, "the manifest lists no voice lines", file.string()};
  return m;
}

Result<Manifest> read_manifest(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return Error{ErrorCode::not_found, "no such manifest", file.string()};
  if (fs::is_directory(file, ec)) return Error{ErrorCode::invalid_argument, "is a folder, not a manifest", file.string()};
  std::ifstream in(file, std::ios::binary);
  if (!in) return Error{ErrorCode::io, "cannot read the manifest", file.string()};
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  if (text.find('\0') != std::string::npos)
    return Error{ErrorCode::invalid_data, "not a text file (it holds NUL bytes)", file.string()};
  return parse_manifest(text, file);
}

Result<Shard> parse_shard(std::string_view text) {
  Shard s;
  char slash = 0;
  std::istringstream in{std::string(text)};
  long long k = 0, n = 0;
  if (!(in >> k >> slash >> n) || slash != '/' || !in.eof() || n < 1 || k < 1 || k > n)
    return Error{ErrorCode::invalid_argument, "a shard is K/N with 1 <= K <= N, not '" + std::string(text) + "'", "shard"};
  s.index = std::size_t(k);
  s.count = std::size_t(n);
  return s;
}

std::vector<std::size_t> shard_lines(const std::vector<ManifestLine>& lines, const std::vector<double>& durations,
                                     const Shard& shard) {
  std::vector<std::size_t> order(lines.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  auto duration = [&](std::size_t i) { return i < durations.size() ? durations[i] : 0.0; };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (duration(a) != duration(b)) return duration(a) > duration(b);
    if (lines[a].id != lines[b].id) return lines[a].id < lines[b].id;
    return lines[a].audio < lines[b].audio;
  });
  // Longest first, each to the least loaded shard (ties: the lowest-numbered).
  std::vector<double> load(shard.count, 0.0);
  std::vector<std::size_t> mine;
  for (std::size_t i : order) {
    const std::size_t to = std::size_t(std::min_element(load.begin(), load.end()) - load.begin());
    load[to] += std::max(duration(i), 1e-3);
    if (to + 1 == shard.index) mine.push_back(i);
  }
  std::sort(mine.begin(), mine.end());
  return mine;
}

Result<void> replace_atomically(const fs::path& file, const std::function<Result<void>(const fs::path&)>& write) {
  static std::atomic<unsigned long> counter{0};
  const fs::path tmp = file.parent_path() / fmt::format(".{}.tmp-{}-{}", file.filename().string(), ::getpid(), counter++);
  std::error_code ec;
  if (auto w = write(tmp); !w) {
    fs::remove(tmp, ec);
    return w.error();
  }
  fs::rename(tmp, file, ec);
  if (ec) {
    fs::remove(tmp, ec);
    return Error{ErrorCode::io, "cannot rename into place: " + ec.message(), file.string()};
  }
  return {};
}

Result<void> write_atomically(const fs::path& file, std::string_view bytes) {
  return replace_atomically(file, [&](const fs::path& tmp) -> Result<void> {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return Error{ErrorCode::io, "cannot write", tmp.string()};
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out.flush();
    if (!out) return Error{ErrorCode::io, "short write (disk full?)", tmp.string()};
    return {};
  });
}

namespace {

LineResult process_line(const ManifestLine& line, const BatchConfig& config,
                        const animation::PhonemeMap& map, SpeechEngine& engine) {
  const auto t0 = Clock::now();
  LineResult r;
  r.line = line.line;
  r.id = line.id;
  r.audio = line.audio.string();
  auto done = [&](LineStatus status, std::string message) {
    r.status = status;
    r.message = std::move(message);
    r.seconds = seconds_since(t0);
    return r;
  };
  if (!line.problem.empty()) return done(LineStatus::error, line.problem);
  if (config.mode == "transcript" && line.script.empty()) return done(LineStatus::error, "the script is empty");
  const fs::path alignment_file = config.out_dir / (line.id + ".alignment.json");
  const fs::path frames_file = config.out_dir / (line.id + "." + config.frames_extension);
  const std::string script = config.mode == "transcript" ? line.script : std::string();
  if (config.resume && newer(alignment_file, line.audio) && newer(frames_file, line.audio)) {
    const auto made_from = read_provenance(alignment_file);
    if (made_from && made_from->script == script && made_from->mode == config.mode) {
      r.outputs = {alignment_file.string(), frames_file.string()};
      auto d = audio_file_duration(line.audio);
      r.audio_s = d ? *d : 0.0;
      if (made_from->status == to_string(LineStatus::script_mismatch))
        return done(LineStatus::script_mismatch, std::string("(an earlier run) ") + kMismatch);
      return done(LineStatus::skipped, "outputs complete, newer than the audio, from the same script");
    }
  }
  try {
    auto clip = load_audio(line.audio);
    if (!clip) return done(LineStatus::error, clip.error().describe());
    r.audio_s = clip->duration();
    LineStatus status = LineStatus::ok;
    std::string message;
    Result<Alignment> alignment = Error{ErrorCode::internal, "not aligned", "batch"};
    if (config.mode == "transcript") {
      AlignReport report;
      alignment = engine.align_transcript(*clip, line.script, &report);
      if (alignment && !report.used_recognition) {
        for (const TimedWord& w : alignment->words)
          if (!w.in_audio) r.words_not_in_audio.push_back(w.word);
        r.unscripted = alignment->unscripted;
      }
      if (alignment && report.used_recognition) {
        status = LineStatus::script_mismatch;
        message = kMismatch;
      } else if (alignment && !report.lts_words.empty()) {
        std::string words;
        for (const auto& w : report.lts_words) words += (words.empty() ? "" : ", ") + w;
        message = "pronounced by letter-to-sound rules: " + words;
      }
    } else {
      alignment = engine.recognize(*clip);
    }
    if (!alignment) return done(LineStatus::error, alignment.error().describe());
    animation::AnimationConfig animation_config;
    animation_config.fps = config.fps;
    auto frames = animation::animate_speech(*alignment, map, animation_config, clip->samples, clip->sample_rate);
    if (!frames) return done(LineStatus::error, frames.error().describe());
    nlohmann::json aligned = animation::alignment_to_json(*alignment);
    aligned["batch"] = {{"script", script}, {"mode", config.mode}, {"status", to_string(status)}};
    // The animation first, the alignment (which --resume reads) last: a run killed between the two
    // leaves no alignment that vouches for a missing or older animation.
    const auto write_frames = [&](const fs::path& tmp) -> Result<void> {
      if (config.write_frames) return config.write_frames(tmp, *frames, config.fps);
      return animation::write_text_file(tmp.string(), animation::frames_to_json(*frames, config.fps));
    };
    if (auto w = replace_atomically(frames_file, write_frames); !w) return done(LineStatus::error, w.error().describe());
    if (auto w = write_atomically(alignment_file, aligned.dump(2) + "\n"); !w)
      return done(LineStatus::error, w.error().describe());
    r.outputs = {alignment_file.string(), frames_file.string()};
    return done(status, message);
  } catch (const std::exception& e) {
    return done(LineStatus::error, std::string("internal error: ") + e.what());
  }
}

}  // namespace

Result<BatchReport> run_batch(const Manifest& manifest, const std::vector<std::size_t>& selected,
                              const BatchConfig& config,
                              const std::function<void(std::size_t, std::size_t)>& progress) {
  const auto t0 = Clock::now();
  if (config.mode != "transcript" && config.mode != "recognize")
    return Error{ErrorCode::invalid_argument, "mode '" + config.mode + "' (transcript or recognize)", "batch"};
  if (config.frames_extension.empty() || config.frames_extension.find('/') != std::string::npos)
    return Error{ErrorCode::invalid_argument, "the animation's file extension '" + config.frames_extension + "'", "batch"};
  if (!(config.fps >= 1.0 && config.fps <= 1000.0))
    return Error{ErrorCode::invalid_argument, "fps must be in [1, 1000]", "batch"};
  for (std::size_t i : selected)
    if (i >= manifest.lines.size()) return Error{ErrorCode::invalid_argument, "a selected line is not in the manifest", "batch"};
  std::error_code ec;
  fs::create_directories(config.out_dir, ec);
  if (ec) return Error{ErrorCode::io, "cannot make the output folder: " + ec.message(), config.out_dir.string()};
  const fs::path probe = config.out_dir / ".persona-batch-write-test";
  if (auto w = write_atomically(probe, "ok\n"); !w)
    return Error{ErrorCode::io, "the output folder is not writable", config.out_dir.string()};
  fs::remove(probe, ec);
  const std::string map_path =
      config.phoneme_map.empty() ? std::string(PERSONA_ASSETS_DIR) + "/phoneme_map/phone_to_units.json" : config.phoneme_map.string();
  auto map = animation::load_phoneme_map(map_path);
  if (!map) return map.error();

  unsigned jobs = config.jobs ? config.jobs : std::max(1u, std::thread::hardware_concurrency());
  jobs = unsigned(std::max<std::size_t>(1, std::min<std::size_t>(jobs, selected.size())));
  BatchReport report;
  report.manifest = manifest.file.string();
  report.jobs = jobs;
  report.lines.resize(selected.size());

  std::atomic<std::size_t> next{0}, done{0};
  std::mutex mutex;  // guards first_error, startup and the progress callback
  std::optional<Error> first_error;
  double startup = 0;
  // Each worker has its own speech engine: PocketSphinx decoders are not shared between threads.
  auto work = [&] {
    const auto started = Clock::now();
    SpeechConfig speech = config.speech;
    speech.threads = 1;
    auto engine = SpeechEngine::create(speech);
    if (engine && config.mode == "recognize")
      if (auto ready = engine->prepare_recognition(); !ready) engine = ready.error();
    {
      std::lock_guard lock(mutex);
      startup = std::max(startup, seconds_since(started));
      if (!engine) {
        if (!first_error) first_error = engine.error();
        return;
      }
    }
    for (std::size_t k = next++; k < selected.size(); k = next++) {
      {
        std::lock_guard lock(mutex);
        if (first_error) return;
      }
      const ManifestLine& line = manifest.lines[selected[k]];
      report.lines[k] = process_line(line, config, *map, *engine);
      const LineResult& r = report.lines[k];
      if (r.status == LineStatus::error || r.status == LineStatus::script_mismatch)
        log::warn("batch: line {} ({}): {}", r.line, r.id, r.message);
      const std::size_t n = ++done;
      std::lock_guard lock(mutex);
      if (progress) progress(n, selected.size());
    }
  };
  std::vector<std::thread> threads;
  for (unsigned j = 1; j < jobs; ++j) threads.emplace_back(work);
  work();
  for (auto& t : threads) t.join();
  if (first_error) return *first_error;
  std::sort(report.lines.begin(), report.lines.end(), [](const LineResult& a, const LineResult& b) { return a.line < b.line; });
  report.startup_s = startup;
  report.wall_s = seconds_since(t0);
  return report;
}

namespace {

// A line's words not in the audio and speech outside its script; reports written before they were
// reported lack both.
void read_deviations(const nlohmann::json& line, LineResult& out) {
  if (const auto words = line.find("words_not_in_audio"); words != line.end())
    out.words_not_in_audio = words->get<std::vector<std::string>>();
  if (const auto speech = line.find("unscripted"); speech != line.end())
    for (auto u = speech->begin(); u != speech->end(); ++u) {
      UnscriptedSpeech heard;
      heard.start = u->at("start").get<double>();
      heard.end = u->at("end").get<double>();
      heard.heard = u->at("heard").get<std::string>();
      out.unscripted.push_back(std::move(heard));
    }
}

}  // namespace

nlohmann::json report_to_json(const BatchReport& report) {
  nlohmann::json lines = nlohmann::json::array();
  std::map<std::string, int> counts;
  for (const char* s : kStatusNames) counts[s] = 0;
  double audio = 0;
  const auto ms = [](double s) { return std::round(s * 1000.0) / 1000.0; };
  for (const LineResult& l : report.lines) {
    ++counts[to_string(l.status)];
    audio += l.audio_s;
    nlohmann::json unscripted = nlohmann::json::array();
    for (const UnscriptedSpeech& u : l.unscripted)
      unscripted.push_back({{"start", ms(u.start)}, {"end", ms(u.end)}, {"heard", u.heard}});
    lines.push_back({{"line", l.line}, {"id", l.id}, {"audio", l.audio}, {"status", to_string(l.status)},
                     {"message", l.message}, {"audio_s", ms(l.audio_s)}, {"seconds", ms(l.seconds)},
                     {"outputs", l.outputs}, {"words_not_in_audio", l.words_not_in_audio},
                     {"unscripted", unscripted}});
  }
  return {{"format", "persona-batch-report"}, {"version", 1}, {"manifest", report.manifest}, {"shard", report.shard},
          {"jobs", report.jobs}, {"wall_s", std::round(report.wall_s * 1000.0) / 1000.0},
          {"startup_s", std::round(report.startup_s * 1000.0) / 1000.0},
          {"audio_s", std::round(audio * 1000.0) / 1000.0}, {"all_ok", report.all_ok()}, {"counts", counts},
          {"lines", lines}};
}

Result<BatchReport> report_from_json(const nlohmann::json& j, std::string_view source) {
  const std::string where(source);
  try {
    if (!j.is_object() || j.value("format", "") != "persona-batch-report")
      return Error{ErrorCode::invalid_data, "not a persona batch report", where};
    BatchReport r;
    r.manifest = j.at("manifest").get<std::string>();
    r.shard = j.at("shard").get<std::string>();
    r.jobs = j.at("jobs").get<unsigned>();
    r.wall_s = j.at("wall_s").get<double>();
    r.startup_s = j.at("startup_s").get<double>();
    for (const auto& l : j.at("lines")) {
      LineResult x;
      x.line = l.at("line").get<std::size_t>();
      x.id = l.at("id").get<std::string>();
      x.audio = l.at("audio").get<std::string>();
      const std::string status = l.at("status").get<std::string>();
      const auto* found = std::find(std::begin(kStatusNames), std::end(kStatusNames), status);
      if (found == std::end(kStatusNames)) return Error{ErrorCode::invalid_data, "unknown status '" + status + "'", where};
      x.status = static_cast<LineStatus>(found - std::begin(kStatusNames));
      x.message = l.at("message").get<std::string>();
      x.audio_s = l.at("audio_s").get<double>();
      x.seconds = l.at("seconds").get<double>();
      x.outputs = l.at("outputs").get<std::vector<std::string>>();
      read_deviations(l, x);
      r.lines.push_back(std::move(x));
    }
    return r;
  } catch (const nlohmann::json::exception& e) {
    return Error{ErrorCode::invalid_data, std::string("malformed batch report: ") + e.what(), where};
  }
}

Result<BatchReport> read_report(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return Error{ErrorCode::not_found, "cannot open the report", file.string()};
  try {
    return report_from_json(nlohmann::json::parse(in), file.string());
  } catch (const nlohmann::json::exception& e) {
    return Error{ErrorCode::invalid_data, std::string("not JSON: ") + e.what(), file.string()};
  }
}

Result<void> write_report(const BatchReport& report, const fs::path& file) {
  return write_atomically(file, report_to_json(report).dump(2) + "\n");
}

Result<BatchReport> merge_reports(const std::vector<BatchReport>& reports) {
  if (reports.empty()) return Error{ErrorCode::invalid_argument, "no reports to merge", "batch"};
  BatchReport merged;
  merged.manifest = reports.front().manifest;
  merged.shard = "merged";
  merged.jobs = 0;
  std::map<std::size_t, std::string> shard_of_line;
  for (const BatchReport& r : reports) {
    if (r.manifest != merged.manifest)
      return Error{ErrorCode::invalid_data, "reports of different manifests: " + merged.manifest + " and " + r.manifest, "batch"};
    merged.wall_s = std::max(merged.wall_s, r.wall_s);
    merged.startup_s = std::max(merged.startup_s, r.startup_s);
    merged.jobs += r.jobs;
    for (const LineResult& l : r.lines) {
      const auto [it, inserted] = shard_of_line.emplace(l.line, r.shard);
      if (!inserted)
        return Error{ErrorCode::invalid_data,
                     fmt::format("line {} ({}) is in the reports of shard {} and shard {}", l.line, l.id, it->second, r.shard),
                     "batch"};
      merged.lines.push_back(l);
    }
  }
  std::sort(merged.lines.begin(), merged.lines.end(), [](const LineResult& a, const LineResult& b) { return a.line < b.line; });
  return merged;
}

std::string summary_table(const BatchReport& report) {
  std::map<std::string, int> counts;
  double audio = 0, busy = 0;
  for (const LineResult& l : report.lines) {
    ++counts[to_string(l.status)];
    if (l.status != LineStatus::skipped) {
      audio += l.audio_s;
      busy += l.seconds;
    }
  }
  std::string out = "| status | lines |\n|---|---|\n";
  for (const char* s : kStatusNames) out += fmt::format("| {} | {} |\n", s, counts[s]);
  out += fmt::format("\n{} lines, {:.1f} s of audio processed in {:.1f} s wall ({} jobs, start-up {:.2f} s): {:.1f}x real time",
                     report.lines.size(), audio, report.wall_s, report.jobs, report.startup_s,
                     report.wall_s > 0 ? audio / report.wall_s : 0.0);
  if (audio > 0) out += fmt::format("; {:.3f} s of work per second of audio", busy / audio);
  out += "\n";
  bool header = false;
  for (const LineResult& l : report.lines) {
    if (l.status != LineStatus::error && l.status != LineStatus::script_mismatch) continue;
    if (!header) out += "\n| line | id | status | message |\n|---|---|---|---|\n";
    header = true;
    out += fmt::format("| {} | {} | {} | {} |\n", l.line, l.id, to_string(l.status), l.message);
  }
  header = false;
  for (const LineResult& l : report.lines) {
    if (l.words_not_in_audio.empty() && l.unscripted.empty()) continue;
    if (!header) out += "\n| line | id | script words not in the audio | heard outside the script |\n|---|---|---|---|\n";
    header = true;
    std::string missing, heard;
    for (const auto& w : l.words_not_in_audio) missing += (missing.empty() ? "" : ", ") + w;
    for (const auto& u : l.unscripted)
      heard += fmt::format("{}{:.2f}-{:.2f} s \"{}\"", heard.empty() ? "" : "; ", u.start, u.end, u.heard);
    out += fmt::format("| {} | {} | {} | {} |\n", l.line, l.id, missing, heard);
  }
  return out;
}

}  // namespace persona::batch
