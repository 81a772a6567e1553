// persona_align_eval: known-script mode on a folder of real speech (<dir>/transcripts.tsv
// "id<TAB>text", <dir>/wav16k/<id>.wav), one decoding thread. Per file: whether the script fell back
// to recognition, the share of its words found, speech outside it, CPU time as a multiple of real
// time, and (speech-dev's four reference files) word boundaries within 20 and 50 ms. Then every file
// against the scripts of other files (--wrong K: the files K, 2K, ... further on in the list):
// the share reported as not matching: the script thrown away, or, where most of it is the audio's
// own line (a script with words the actor left out), every word of it the audio's line lacks
// reported as not in the audio, and speech outside it listed where the audio's line has words it
// lacks. With --edits, every script of three words or more edited three ways, each alone: a word
// dropped (the audio has it and the script not: it should be listed as speech outside the
// script), a word of another line added (it should be reported not in the audio), a word changed
// for one of another line (both); and the words the edit left alone against the unedited
// alignment.
//
//   persona_align_eval DIR [--wrong K] [--offsets N] [--edits]
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>

#include "persona/core/log.h"
#include "persona/tracker/audio.h"
#include "persona/tracker/speech.h"
#include "reference_alignments.h"
#include "script_edits.h"

using namespace persona;
namespace fs = std::filesystem;

namespace {

// What the known-script report says, where the library has it (builds before per-word reporting
// lack these fields; the same tool measures both).
template <class A>
std::size_t words_not_found(const A& a) {
  if constexpr (requires { a.words.front().in_audio; }) {
    std::size_t n = 0;
    for (const auto& w : a.words) n += w.in_audio ? 0 : 1;
    return n;
  } else {
    return 0;
  }
}
template <class A>
std::size_t unscripted(const A& a) {
  if constexpr (requires { a.unscripted.size(); }) return a.unscripted.size();
  else return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: persona_align_eval DIR [--wrong K] [--offsets N]\n";
    return 2;
  }
  set_log_level(std::getenv("PERSONA_TEST_DEBUG") ? LogLevel::debug : LogLevel::error);  // debug: why a file fell back
  const fs::path dir = argv[1];
  std::size_t wrong_step = 0, offsets = 1;
  bool edits = false;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--edits") edits = true;
    else if (a == "--wrong" && i + 1 < argc) wrong_step = std::stoul(argv[++i]);
    else if (a == "--offsets" && i + 1 < argc) offsets = std::stoul(argv[++i]);
  }
  std::vector<std::pair<std::string, std::string>> files;
  {
    std::ifstream in(dir / "transcripts.tsv");
    std::string line;
    while (std::getline(in, line)) {
      const auto tab = line.find('\t');
      if (tab == std::string::npos || line.compare(0, 3, "id\t") == 0) continue;
      if (fs::exists(dir / "wav16k" / (line.substr(0, tab) + ".wav"))) files.emplace_back(line.substr(0, tab), line.substr(tab + 1));
    }
  }
  std::map<std::string, std::vector<reference::RefWord>> refs;
  if (fs::exists(dir / "alignments"))
    for (auto& [id, r] : reference::speech_dev_references(dir)) refs[id] = std::move(r);
  SpeechConfig cfg;
  cfg.threads = 1;
  auto engine = SpeechEngine::create(cfg);
  if (!engine) {
    std::cerr << engine.error().describe() << "\n";
    return 1;
  }
  if (auto ready = engine->prepare_recognition(); !ready) {
    std::cerr << ready.error().describe() << "\n";
    return 1;
  }
  std::vector<AudioClip> clips;
  for (const auto& f : files) {
    auto c = load_audio(dir / "wav16k" / (f.first + ".wav"));
    if (!c) {
      std::cerr << c.error().describe() << "\n";
      return 1;
    }
    clips.push_back(std::move(c.value()));
  }
  std::size_t fallbacks = 0, w20 = 0, w50 = 0, wt = 0;
  std::vector<std::optional<Alignment>> own(files.size());  // each file aligned to its own script
  std::string notes;
  double audio = 0, cpu = 0;
  std::printf("| file | s | fallback | gap / frame | unaligned | words not found | unscripted | within 20 ms | within 50 ms | x real time |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (std::size_t i = 0; i < files.size(); ++i) {
    AlignReport rep;
    const std::clock_t c0 = std::clock();
    auto a = engine->align_transcript(clips[i], files[i].second, &rep);
    const double sec = double(std::clock() - c0) / CLOCKS_PER_SEC;
    if (!a) {
      std::printf("| %s | error: %s |\n", files[i].first.c_str(), a.error().describe().c_str());
      continue;
    }
    audio += clips[i].duration();
    cpu += sec;
    if (!rep.used_recognition) own[i] = *a;
    fallbacks += rep.used_recognition ? 1 : 0;
    if (rep.used_recognition && !rep.warnings.empty()) notes += files[i].first + ": " + rep.warnings.front() + "\n";
    std::string b20 = "", b50 = "";
    if (auto r = refs.find(files[i].first); r != refs.end()) {
      auto [x20, t] = reference::word_agreement(r->second, *a, 0.020);
      auto [x50, t2] = reference::word_agreement(r->second, *a, 0.050);
      w20 += x20;
      w50 += x50;
      wt += t;
      b20 = std::to_string(x20) + "/" + std::to_string(t);
      b50 = std::to_string(x50) + "/" + std::to_string(t2);
    }
    const std::string gap = rep.reference_scored ? fmt::format("{:.1f}", rep.score_gap_per_frame) : "-";
    std::printf("| %s | %.1f | %s | %s | %.0f%% | %zu/%zu | %zu | %s | %s | %.3f |\n", files[i].first.c_str(),
                clips[i].duration(), rep.used_recognition ? "**yes**" : "no", gap.c_str(), 100 * rep.unaligned_speech,
                words_not_found(*a), a->words.size(), unscripted(*a),
                b20.c_str(), b50.c_str(), sec / clips[i].duration());
  }
  std::printf("\n%s", notes.c_str());
  std::printf("matching scripts: %zu of %zu fell back; word boundaries %zu/%zu (%.1f%%) within 20 ms, %zu (%.1f%%) "
              "within 50 ms; %.4f x real time (CPU, %.1f s of audio)\n",
              fallbacks, files.size(), w20, wt, wt ? 100.0 * w20 / wt : 0.0, w50, wt ? 100.0 * w50 / wt : 0.0,
              audio > 0 ? cpu / audio : 0.0, audio);
  if (edits) {
    std::map<std::string, reference::EditTally> tally;
    for (std::size_t i = 0; i < files.size(); ++i) {
      if (!own[i]) continue;  // its own script fell back: nothing to measure an edit against
      const std::vector<std::string> w = normalize_text(files[i].second);
      if (w.size() != own[i]->words.size()) continue;
      const std::string foreign = reference::foreign_word(w, normalize_text(files[(i + 1) % files.size()].second));
      for (const reference::ScriptEdit& e : reference::edits_of(w, foreign)) {
        AlignReport rep;
        const std::string script = reference::joined(e.words);
        auto a = engine->align_transcript(clips[i], script, &rep);
        const bool held = a && !rep.used_recognition && a->words.size() == e.words.size();
        const auto o = tally[e.kind].add(e, *own[i], held ? &*a : nullptr);
        if (!o)
          std::printf("%s: %s '%s' fell back\n", files[i].first.c_str(), e.kind, script.c_str());
        else if (!o->added_reported || !o->dropped_listed || !o->wrongly_missing.empty())
          std::printf("%s: %s '%s':%s%s%s\n", files[i].first.c_str(), e.kind, script.c_str(),
                      o->added_reported ? "" : " the added word aligned;", o->dropped_listed ? "" : " the dropped word not listed;",
                      o->wrongly_missing.empty() ? "" : (" reported not in the audio: " + reference::joined(o->wrongly_missing)).c_str());
      }
    }
    for (const auto& [kind, t] : tally)
      std::printf("edits, a word %s: %zu scripts, %zu fell back;%s%s %zu other words reported not in the audio; "
                  "%zu/%zu (%.1f%%) boundaries of the words left alone within 20 ms of the unedited alignment\n",
                  kind.c_str(), t.trials, t.fell_back,
                  t.added ? fmt::format(" {} of {} words put in reported not in the audio;", t.added_reported, t.added).c_str() : "",
                  t.dropped ? fmt::format(" {} of {} spoken words taken out listed as outside the script;", t.dropped_listed, t.dropped).c_str() : "",
                  t.wrongly_missing, t.within_20ms, t.boundaries, 100.0 * t.boundary_share());
  }
  if (wrong_step == 0) return 0;
  std::size_t caught = 0, parted = 0, trials = 0;
  for (std::size_t i = 0; i < files.size(); ++i) {
    for (std::size_t o = 1; o <= offsets; ++o) {
      const std::size_t j = (i + o * wrong_step) % files.size();
      if (j == i || files[j].second == files[i].second) continue;
      AlignReport rep;
      auto a = engine->align_transcript(clips[i], files[j].second, &rep);
      if (!a) continue;
      ++trials;
      const bool reported = rep.script_mismatch || reference::deviations_reported(*a, files[i].second);
      if (reported) ++caught;
      if (reported && !rep.script_mismatch) ++parted;
      if (!reported)
        std::printf("not caught: audio %s with the script of %s (gap %.1f/frame, %.0f%% unaligned, %.0f%% of words found)\n",
                    files[i].first.c_str(), files[j].first.c_str(), rep.score_gap_per_frame, 100 * rep.unaligned_speech,
                    100 * rep.words_found);
    }
  }
  std::printf("wrong scripts: %zu of %zu (%.1f%%) reported as not matching (%zu of them aligned, with where they part "
              "from the audio's line)\n",
              caught, trials, trials ? 100.0 * caught / trials : 0.0, parted);
  return 0;
}
