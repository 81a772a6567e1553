// Whole batches (batch.h) of flite lines with real PocketSphinx models: every line's outputs and
// status, broken lines reported without stopping the batch, --resume, shards merged.
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "persona/tracker/animation_io.h"
#include "persona/tracker/audio.h"
#include "persona/tracker/batch.h"
#include "persona/tracker/synth.h"
#include "support/test_env.h"

namespace persona::batch {
namespace {
namespace fs = std::filesystem;

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Three flite lines (two voices), a line with the wrong script, a missing file, a file that is not
// audio and a line without a script, in `dir`; the manifest's path.
fs::path make_library(const fs::path& dir) {
  auto say = [&](const std::string& file, const std::string& text, const std::string& voice) {
    auto u = synth::synthesize(text, voice);
    if (!u) throw std::runtime_error(u.error().describe());
    if (auto w = save_wav(dir / file, u->samples, u->sample_rate); !w) throw std::runtime_error(w.error().describe());
  };
  say("a.wav", "The birch canoe slid on the smooth planks.", "slt");
  say("b.wav", "Glue the sheet to the dark blue background.", "kal16");
  say("c.wav", "It is easy to tell the depth of a well.", "slt");
  std::ofstream(dir / "not_audio.wav") << "this is not a sound";
  std::ofstream m(dir / "lines.tsv");
  m << "a.wav\tThe birch canoe slid on the smooth planks.\n"
    << "b.wav\tGlue the sheet to the dark blue background.\tline_b\n"
    << "c.wav\tThe birch canoe slid on the smooth planks.\twrong_script\n"
    << "missing.wav\tHello there.\n"
    << "not_audio.wav\tHello there.\n"
    << "c.wav\t\tno_script\n";
  return dir / "lines.tsv";
}

std::vector<std::size_t> all_lines(const Manifest& m) {
  std::vector<std::size_t> v;
  for (std::size_t i = 0; i < m.lines.size(); ++i) v.push_back(i);
  return v;
}

const LineResult& line_of(const BatchReport& r, const std::string& id) {
  for (const auto& l : r.lines)
    if (l.id == id) return l;
  throw std::runtime_error("no line " + id);
}

TEST(Batch, EveryLineIsProcessedOrSaysWhyNot) {
  const test::TempDir tmp;
  auto manifest = read_manifest(make_library(tmp.path()));
  ASSERT_TRUE(manifest.ok()) << manifest.error().describe();
  BatchConfig config;
  config.out_dir = tmp / "out";
  config.jobs = 2;
  std::size_t calls = 0;
  auto report = run_batch(*manifest, all_lines(*manifest), config, [&](std::size_t done, std::size_t total) {
    ++calls;
    EXPECT_LE(done, total);
  });
  ASSERT_TRUE(report.ok()) << report.error().describe();
  std::fputs(summary_table(*report).c_str(), stdout);
  EXPECT_EQ(calls, 6u);
  ASSERT_EQ(report->lines.size(), 6u);
  EXPECT_EQ(line_of(*report, "a").status, LineStatus::ok);
  EXPECT_EQ(line_of(*report, "line_b").status, LineStatus::ok);
  EXPECT_EQ(line_of(*report, "wrong_script").status, LineStatus::script_mismatch);
  EXPECT_EQ(line_of(*report, "missing").status, LineStatus::error);
  EXPECT_NE(line_of(*report, "missing").message.find("no such audio file"), std::string::npos);
  EXPECT_EQ(line_of(*report, "not_audio").status, LineStatus::error);
  EXPECT_NE(line_of(*report, "not_audio").message.find("not a readable audio file"), std::string::npos);
  EXPECT_EQ(line_of(*report, "no_script").status, LineStatus::error);
  EXPECT_FALSE(report->all_ok());

  // Each line that worked: its alignment (words of its script) and a frame per 1/30 s of its audio.
  for (const std::string id : {"a", "line_b"}) {
    const LineResult& l = line_of(*report, id);
    auto alignment = animation::read_alignment_json((config.out_dir / (id + ".alignment.json")).string());
    ASSERT_TRUE(alignment.ok()) << alignment.error().describe();
    EXPECT_EQ(alignment->words.size(), 8u) << id;
    auto frames = animation::parse_frames_json(slurp(config.out_dir / (id + ".json")));
    ASSERT_TRUE(frames.ok()) << frames.error().describe();
    EXPECT_NEAR(double(frames->size()), l.audio_s * 30.0, 2.0) << id;
    EXPECT_GT(l.audio_s, 2.0);
  }
  // No temporary file left behind; the report survives a round trip through JSON.
  for (const auto& entry : fs::directory_iterator(config.out_dir))
    EXPECT_NE(entry.path().filename().string().front(), '.') << entry.path();
  auto again = report_from_json(report_to_json(*report), "round trip");
  ASSERT_TRUE(again.ok()) << again.error().describe();
  EXPECT_EQ(report_to_json(*again).at("lines"), report_to_json(*report).at("lines"));
}

// An actor who skips a word of the script and adds a phrase of their own: the lines still align, and
// the report says which script word is not in the audio and what was heard outside the script.
TEST(Batch, ReportsWhereALinePartsFromItsScript) {
  const test::TempDir tmp;
  for (const auto& [file, text] : {std::pair<std::string, std::string>{"skip.wav", "Glue the sheet to the blue background."},
                                   {"add.wav", "It is easy to tell, my old friend, the depth of a well."}}) {
    auto u = synth::synthesize(text, "slt");
    ASSERT_TRUE(u) << u.error().describe();
    ASSERT_TRUE(save_wav(tmp / file, u->samples, u->sample_rate));
  }
  std::ofstream(tmp / "lines.tsv") << "skip.wav\tGlue the sheet to the dark blue background.\tskip\n"
                                   << "add.wav\tIt is easy to tell the depth of a well.\tadd\n";
  auto manifest = read_manifest(tmp / "lines.tsv");
  ASSERT_TRUE(manifest.ok()) << manifest.error().describe();
  BatchConfig config;
  config.out_dir = tmp / "out";
  config.jobs = 1;
  auto report = run_batch(*manifest, all_lines(*manifest), config);
  ASSERT_TRUE(report.ok()) << report.error().describe();
  const std::string table = summary_table(*report);
  std::fputs(table.c_str(), stdout);
  const LineResult& skip = line_of(*report, "skip");
  EXPECT_EQ(skip.status, LineStatus::ok) << skip.message;
  EXPECT_EQ(skip.words_not_in_audio, std::vector<std::string>{"dark"});
  EXPECT_TRUE(skip.unscripted.empty());
  const LineResult& add = line_of(*report, "add");
  EXPECT_EQ(add.status, LineStatus::ok) << add.message;
  EXPECT_TRUE(add.words_not_in_audio.empty());
  ASSERT_EQ(add.unscripted.size(), 1u) << "the added phrase is reported, as one stretch";
  EXPECT_GT(add.unscripted.front().end, add.unscripted.front().start);
  // By the words recognition hears there, not as the hesitations the grammar took it for ("hmm um um").
  EXPECT_NE(add.unscripted.front().heard.find("friend"), std::string::npos) << add.unscripted.front().heard;
  EXPECT_NE(table.find("script words not in the audio"), std::string::npos);
  EXPECT_NE(table.find("dark"), std::string::npos);
  // Both survive the JSON round trip; a report of before them reads as none.
  auto again = report_from_json(report_to_json(*report), "round trip");
  ASSERT_TRUE(again.ok()) << again.error().describe();
  EXPECT_EQ(report_to_json(*again).at("lines"), report_to_json(*report).at("lines"));
  auto old = report_to_json(*report);
  for (auto& l : old.at("lines")) {
    l.erase("words_not_in_audio");
    l.erase("unscripted");
  }
  auto read_old = report_from_json(old, "an older report");
  ASSERT_TRUE(read_old.ok()) << read_old.error().describe();
  EXPECT_TRUE(read_old->lines.front().words_not_in_audio.empty());
}

TEST(Batch, ResumeSkipsWhatIsCompleteAndRedoesWhatChanged) {
  const test::TempDir tmp;
  const fs::path manifest_file = make_library(tmp.path());
  auto manifest = read_manifest(manifest_file);
  ASSERT_TRUE(manifest.ok());
  BatchConfig config;
  config.out_dir = tmp / "out";
  config.jobs = 1;
  ASSERT_TRUE(run_batch(*manifest, all_lines(*manifest), config).ok());
  config.resume = true;
  auto resumed = run_batch(*manifest, all_lines(*manifest), config);
  ASSERT_TRUE(resumed.ok());
  EXPECT_EQ(line_of(*resumed, "a").status, LineStatus::skipped);
  EXPECT_EQ(line_of(*resumed, "line_b").status, LineStatus::skipped);
  EXPECT_EQ(line_of(*resumed, "wrong_script").status, LineStatus::script_mismatch);  // still says so
  EXPECT_EQ(line_of(*resumed, "missing").status, LineStatus::error);

  // A run killed after line a's animation and before its alignment; line b's script edited.
  fs::remove(config.out_dir / "a.alignment.json");
  std::string text = slurp(manifest_file);
  text.replace(text.find("dark blue background."), 21, "dark blue backgrounds.");
  std::ofstream(manifest_file) << text;
  auto edited = read_manifest(manifest_file);
  ASSERT_TRUE(edited.ok());
  auto redone = run_batch(*edited, all_lines(*edited), config);
  ASSERT_TRUE(redone.ok());
  EXPECT_EQ(line_of(*redone, "a").status, LineStatus::ok);
  EXPECT_EQ(line_of(*redone, "line_b").status, LineStatus::ok);
  EXPECT_TRUE(fs::exists(config.out_dir / "a.alignment.json"));
}

TEST(Batch, ShardsMergeIntoEveryLineOnce) {
  const test::TempDir tmp;
  auto manifest = read_manifest(make_library(tmp.path()));
  ASSERT_TRUE(manifest.ok());
  std::vector<double> durations;
  for (const auto& l : manifest->lines) {
    auto d = audio_file_duration(l.audio);
    durations.push_back(d ? *d : 0.0);
  }
  std::vector<BatchReport> reports;
  for (std::size_t k = 1; k <= 2; ++k) {
    BatchConfig config;
    config.out_dir = tmp / "out";
    config.jobs = 1;
    auto r = run_batch(*manifest, shard_lines(manifest->lines, durations, Shard{k, 2}), config);
    ASSERT_TRUE(r.ok()) << r.error().describe();
    r->shard = std::to_string(k) + "/2";
    EXPECT_LT(r->lines.size(), manifest->lines.size());
    ASSERT_TRUE(write_report(*r, tmp / ("report" + std::to_string(k) + ".json")).ok());
    auto read = read_report(tmp / ("report" + std::to_string(k) + ".json"));
    ASSERT_TRUE(read.ok()) << read.error().describe();
    reports.push_back(*read);
  }
  auto merged = merge_reports(reports);
  ASSERT_TRUE(merged.ok()) << merged.error().describe();
  ASSERT_EQ(merged->lines.size(), manifest->lines.size());
  for (std::size_t i = 0; i < manifest->lines.size(); ++i) EXPECT_EQ(merged->lines[i].line, manifest->lines[i].line);
  auto twice = merge_reports({reports[0], reports[0]});
  ASSERT_FALSE(twice.ok());
  EXPECT_EQ(twice.error().code, ErrorCode::invalid_data);
  EXPECT_EQ(read_report(tmp / "lines.tsv").error().code, ErrorCode::invalid_data);
}

TEST(Batch, AnOutputFolderThatCannotBeWrittenStopsItClearly) {
  const test::TempDir tmp;
  auto manifest = read_manifest(make_library(tmp.path()));
  ASSERT_TRUE(manifest.ok());
  BatchConfig config;
  config.out_dir = tmp / "a.wav" / "out";  // under a file
  auto r = run_batch(*manifest, all_lines(*manifest), config);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::io) << r.error().describe();
  config.out_dir = tmp / "out";
  config.mode = "phones";
  EXPECT_EQ(run_batch(*manifest, all_lines(*manifest), config).error().code, ErrorCode::invalid_argument);
}

}  // namespace
}  // namespace persona::batch
