// persona batch: a dialogue library in one process (tracker/include/persona/tracker/batch.h). Every
// line's alignment and animation as `persona animate` writes them, into --out-dir, with a report
// (report.json and report.md); --shard K/N for one machine's part, --merge-reports for the parts.
// Exit code 0 when every line succeeded (or was already complete with --resume), 1 when any failed.
#include <cstdio>
#include <string>
#include <vector>

#include "command.h"
#include "frames_output.h"
#include "persona/core/log.h"
#include "persona/tracker/audio.h"
#include "persona/tracker/batch.h"

namespace persona::cli {
namespace {

struct BatchOptions {
  std::string manifest;
  std::string out_dir;
  std::string report;
  unsigned jobs = 0;
  std::string mode = "transcript";
  double fps = 30.0;
  std::string format = "json";
  std::string avatar;
  bool resume = false;
  std::string shard = "1/1";
  std::vector<std::string> merge;
  std::string out;
};

int write_outputs(const batch::BatchReport& report, const std::string& json_file) {
  if (auto w = batch::write_report(report, json_file); !w) return fail_with(w.error());
  std::string md_file = json_file;
  if (md_file.size() > 5 && md_file.substr(md_file.size() - 5) == ".json") md_file.resize(md_file.size() - 5);
  md_file += ".md";
  const std::string table = batch::summary_table(report);
  if (auto w = batch::write_atomically(md_file, table); !w) return fail_with(w.error());
  std::fputs(table.c_str(), stdout);
  log::info("batch: report {} and {}", json_file, md_file);
  return report.all_ok() ? kOk : kFailed;
}

int run_merge(const BatchOptions& o) {
  if (o.out.empty()) {
    log::error("batch: --merge-reports needs --out FILE.json");
    return kUsage;
  }
  std::vector<batch::BatchReport> reports;
  for (const std::string& f : o.merge) {
    auto r = batch::read_report(f);
    if (!r) return fail_with(r.error());
    reports.push_back(std::move(*r));
  }
  auto merged = batch::merge_reports(reports);
  if (!merged) return fail_with(merged.error());
  return write_outputs(*merged, o.out);
}

int run_batch(const BatchOptions& o) {
  if (!o.merge.empty()) return run_merge(o);
  if (o.manifest.empty() || o.out_dir.empty()) {
    log::error("batch: give --manifest and --out-dir (or --merge-reports)");
    return kUsage;
  }
  auto shard = batch::parse_shard(o.shard);
  if (!shard) {
    log::error("{}", shard.error().describe());
    return kUsage;
  }
  auto manifest = batch::read_manifest(o.manifest);
  if (!manifest) return fail_with(manifest.error());
  std::vector<std::size_t> selected;
  if (shard->count == 1) {
    for (std::size_t i = 0; i < manifest->lines.size(); ++i) selected.push_back(i);
  } else {
    // Balanced by duration: the headers only (a missing or broken file counts as zero; its line fails).
    std::vector<double> durations;
    for (const auto& line : manifest->lines) {
      auto d = line.problem.empty() ? audio_file_duration(line.audio) : Result<double>(0.0);
      durations.push_back(d ? *d : 0.0);
    }
    selected = batch::shard_lines(manifest->lines, durations, *shard);
  }
  batch::BatchConfig config;
  config.out_dir = o.out_dir;
  config.jobs = o.jobs;
  config.mode = o.mode;
  config.fps = o.fps;
  // --format's name alone (batch has no --out whose extension could choose it).
  auto chosen = choose_output(o.format, "", o.avatar);
  if (!chosen) return fail_with(chosen.error());
  config.frames_extension = output_extension(chosen->format);
  config.write_frames = [choice = *chosen](const std::filesystem::path& file, const std::vector<FaceState>& frames,
                                           double fps) {
    return write_face_frames(choice.format, file.string(), frames, fps, choice.avatar);
  };
  config.resume = o.resume;
  log::info("batch: {} of {} lines (shard {}) -> {}", selected.size(), manifest->lines.size(), o.shard, o.out_dir);
  Progress progress("batch: lines", selected.size(), 2.0);
  auto report = batch::run_batch(*manifest, selected, config, [&](std::size_t done, std::size_t) { progress.step(done); });
  if (!report) return fail_with(report.error());
  report->shard = o.shard;
  return write_outputs(*report, o.report.empty() ? o.out_dir + "/report.json" : o.report);
}

}  // namespace

PERSONA_COMMAND(
    "batch", "A dialogue library in one process: alignment and animation per voice line, and a report",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<BatchOptions>();
      auto* manifest = sub.add_option("--manifest", o->manifest, "TSV, one voice line per line: audio<TAB>script<TAB>optional id");
      sub.add_option("--out-dir", o->out_dir, "folder for <id>.alignment.json, <id>.json|csv and report.json")->needs(manifest);
      sub.add_option("--report", o->report, "the report's file (default: <out-dir>/report.json; a .md beside it)");
      sub.add_option("--jobs", o->jobs, "worker threads (default: one per core)");
      sub.add_option("--mode", o->mode, "transcript (the manifest's scripts) or recognize")
          ->check(CLI::IsMember({"transcript", "recognize"}))->capture_default_str();
      sub.add_option("--fps", o->fps, "animation frame rate")->check(CLI::Range(1.0, 1000.0))->capture_default_str();
      sub.add_option("--format", o->format, "animation file type: json, csv, arkit-csv (.csv) or gltf (.glb)")
          ->check(CLI::IsMember(kOutputFormatNames))->capture_default_str();
      sub.add_option("--avatar", o->avatar, "glTF avatar with ARKit-named targets for --format gltf; default: the reference head");
      sub.add_flag("--resume", o->resume, "skip lines whose outputs exist, are newer than their audio and came from the same script");
      sub.add_option("--shard", o->shard, "K/N: this machine's part of the manifest, balanced by duration")->capture_default_str();
      auto* merge = sub.add_option("--merge-reports", o->merge, "the shards' report.json files, merged into --out")->excludes(manifest);
      sub.add_option("--out", o->out, "the merged report (with --merge-reports)")->needs(merge);
      return [o] { return run_batch(*o); };
    });

}  // namespace persona::cli
