// persona_speech_wer: word error rate of recognition mode on a folder of real speech
// (<dir>/transcripts.tsv "id<TAB>text", <dir>/wav16k/<id>.wav), for the stock pocketsphinx_continuous
// and for persona with the settings given, in the same run. Prints aggregate figures (--per-file: also per file).
//
//   persona_speech_wer DIR [--stock] [--per-file] [--default] [--speaker-loo] [--config NAME lw beam wbeam wip bestpath(0|1) [-arg value]...]...
// --default: SpeechConfig as it is; --config starts from it and replaces those five settings.
// --per-file also prints each file's error count and hypothesis (to compare settings file by file).
// --speaker-loo: each configuration again with speaker profiles, leave one out: a file is recognised
// with a profile learned from the other files of its group (<dir>/sources.tsv, one speaker a group)
// and their transcripts; files alone in their group stay speaker-independent.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "persona/core/log.h"
#include "persona/tracker/audio.h"
#include "persona/tracker/phone_scoring.h"
#include "persona/tracker/speech.h"
#include "stock_pocketsphinx.h"

using namespace persona;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: persona_speech_wer DIR [--stock] [--config NAME lw beam wbeam wip bestpath [-arg v]...]...\n";
    return 2;
  }
  set_log_level(LogLevel::warn);
  const fs::path dir = argv[1];
  bool stock = false;
  bool per_file = false;
  bool speaker_loo = false;
  std::vector<std::pair<std::string, SpeechConfig>> configs;
  for (int i = 2; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--stock") {
      stock = true;
    } else if (a == "--per-file") {
      per_file = true;
    } else if (a == "--speaker-loo") {
      speaker_loo = true;
    } else if (a == "--config" && i + 6 < argc) {
      SpeechConfig c;
      std::string name = argv[++i];
      c.lm_weight = std::atof(argv[++i]);
      c.beam = std::atof(argv[++i]);
      c.wbeam = std::atof(argv[++i]);
      c.word_insertion_penalty = std::atof(argv[++i]);
      c.bestpath = std::atoi(argv[++i]) != 0;
      while (i + 2 < argc && argv[i + 1][0] == '-' && std::string(argv[i + 1]) != "--config" &&
             std::string(argv[i + 1]) != "--stock" && std::string(argv[i + 1]) != "--per-file" &&
             std::string(argv[i + 1]) != "--speaker-loo") {
        c.recognizer_args.push_back(argv[++i]);
        c.recognizer_args.push_back(argv[++i]);
      }
      configs.emplace_back(name, c);
    } else if (a == "--default") {
      configs.emplace_back("default", SpeechConfig{});
    }
  }
  std::vector<std::pair<std::string, std::string>> items;
  {
    std::ifstream in(dir / "transcripts.tsv");
    std::string line;
    while (std::getline(in, line)) {
      auto tab = line.find('\t');
      if (tab == std::string::npos) continue;
      items.emplace_back(line.substr(0, tab), line.substr(tab + 1));
    }
  }
  if (items.empty()) {
    std::cerr << "no transcripts in " << dir << "\n";
    return 3;
  }
  std::map<std::string, std::string> group_of;  // file id -> speaker group
  {
    std::ifstream in(dir / "sources.tsv");
    std::string line;
    while (std::getline(in, line)) {
      auto tab = line.find('\t');
      if (tab == std::string::npos) continue;
      auto tab2 = line.find('\t', tab + 1);
      group_of[line.substr(0, tab)] = line.substr(tab + 1, tab2 == std::string::npos ? std::string::npos : tab2 - tab - 1);
    }
  }
  std::vector<AudioClip> clips;
  std::vector<std::vector<std::string>> refs;
  double audio_s = 0;
  for (auto& [id, text] : items) {
    auto c = load_audio(dir / "wav16k" / (id + ".wav"));
    if (!c) {
      std::cerr << c.error().describe() << "\n";
      return 1;
    }
    audio_s += c->duration();
    clips.push_back(std::move(c.value()));
    refs.push_back(normalize_text(text));
  }
  std::size_t n_ref = 0;
  for (auto& r : refs) n_ref += r.size();
  std::printf("%zu files, %.1f s of audio, %zu reference words\n", items.size(), audio_s, n_ref);
  if (stock) {
    std::size_t err = 0;
    auto t0 = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < items.size(); ++i) {
      auto hyp = stock_pocketsphinx_hypothesis(dir / "wav16k" / (items[i].first + ".wav"), default_model_dir());
      if (!hyp) {
        std::cerr << hyp.error().describe() << "\n";
        return 1;
      }
      const std::size_t e = scoring::edit_distance(refs[i], normalize_text(*hyp));
      if (per_file) std::printf("  stock %s %zu/%zu\n", items[i].first.c_str(), e, refs[i].size());
      err += e;
    }
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("stock pocketsphinx_continuous: WER %.1f%% (%zu/%zu), %.1f s wall\n", 100.0 * err / n_ref, err, n_ref, s);
  }
  struct Run {
    std::string name;
    SpeechConfig cfg;
    bool loo;  // with leave-one-out speaker profiles
  };
  std::vector<Run> runs;
  for (const auto& [name, cfg] : configs) {
    runs.push_back({name, cfg, false});
    if (speaker_loo) runs.push_back({name + "+speaker-loo", cfg, true});
  }
  for (auto& [name, cfg, loo] : runs) {
    cfg.threads = 1;
    auto e = SpeechEngine::create(cfg);
    if (!e) {
      std::cerr << e.error().describe() << "\n";
      return 1;
    }
    std::size_t err = 0;
    const auto c0 = std::clock();
    double learn_cpu = 0;
    for (std::size_t i = 0; i < clips.size(); ++i) {
      if (loo) {
        std::vector<AudioClip> others;
        std::vector<std::string> scripts;
        for (std::size_t j = 0; j < clips.size(); ++j)
          if (j != i && group_of[items[j].first] == group_of[items[i].first]) {
            others.push_back(clips[j]);
            scripts.push_back(items[j].second);
          }
        const auto l0 = std::clock();
        auto profile = others.empty() ? Result<SpeakerProfile>(Error{ErrorCode::not_found, "alone in its group", {}})
                                      : e->learn_speaker(others, scripts);
        learn_cpu += double(std::clock() - l0) / CLOCKS_PER_SEC;
        if (!e->set_speaker(profile ? std::optional<SpeakerProfile>(*profile) : std::nullopt)) return 1;
      }
      auto a = e->recognize(clips[i]);
      std::vector<std::string> hyp;
      if (a)
        for (auto& w : a->words) hyp.push_back(w.word);
      const std::size_t fe = scoring::edit_distance(refs[i], hyp);
      if (per_file) {
        std::string text;
        for (auto& w : hyp) text += " " + w;
        std::printf("  %s %s %zu/%zu:%s\n", name.c_str(), items[i].first.c_str(), fe, refs[i].size(), text.c_str());
      }
      err += fe;
    }
    const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC - learn_cpu;
    std::printf("%s: WER %.1f%% (%zu/%zu), %.3f x real time (CPU, one thread, incl. phone alignment)\n", name.c_str(),
                100.0 * err / n_ref, err, n_ref, cpu / audio_s);
    std::fflush(stdout);
  }
  return 0;
}
