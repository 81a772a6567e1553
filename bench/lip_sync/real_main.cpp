// persona_lip_sync_real_eval: the audio path's mouth against real talking faces (real_faces.h). For each
// clip of a GRID-style folder (transcripts.tsv, <id>.mpg): Pearson's r at lag 0 between the real
// inner-lip opening and (a) the audio's loudness, what cheap lip flap shows, (b) the avatar's opening
// from phones alone, (c) the avatar's opening with the voice's energy. Prints a markdown table; --plot
// draws one clip's curves. Results: docs/lip_sync.md.
// GCC 12 at -O2 reports a false null dereference inside CLI11's inlined string split.
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "persona/core/log.h"
#include "real_faces.h"

using namespace persona;

namespace {

// Each curve scaled to zero mean and unit variance over its finite values.
std::vector<double> standardised(const std::vector<double>& v) {
  double s = 0, ss = 0;
  int n = 0;
  for (double x : v)
    if (std::isfinite(x)) {
      s += x;
      ss += x * x;
      ++n;
    }
  const double mean = n ? s / n : 0.0, sd = n ? std::sqrt(std::max(1e-12, ss / n - mean * mean)) : 1.0;
  std::vector<double> out;
  for (double x : v) out.push_back((x - mean) / sd);
  return out;
}

bool plot(const bench::RealClip& c, const std::string& title, const std::string& path) {
  const int w = 960, h = 410, left = 50, right = 20, top = 40, bottom = 52;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const double t0 = c.times.front(), t1 = c.times.back();
  auto x_of = [&](double t) { return left + int((t - t0) / std::max(1e-9, t1 - t0) * (w - left - right)); };
  auto y_of = [&](double z) { return top + int((3.0 - std::clamp(z, -3.0, 3.0)) / 6.0 * (h - top - bottom)); };
  cv::line(img, {left, y_of(0)}, {w - right, y_of(0)}, cv::Scalar(220, 220, 220));
  for (int s = 0; s <= int(t1); ++s) {
    cv::line(img, {x_of(s), h - bottom}, {x_of(s), h - bottom + 5}, cv::Scalar(0, 0, 0));
    cv::putText(img, std::to_string(s) + " s", {x_of(s) - 8, h - bottom + 22}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0));
  }
  struct Curve {
    const std::vector<double>* v;
    cv::Scalar colour;
    const char* name;
  };
  const Curve curves[] = {{&c.loudness, cv::Scalar(160, 160, 160), "loudness (RMS)"},
                          {&c.phones_only, cv::Scalar(230, 140, 40), "avatar, phones only"},
                          {&c.energy, cv::Scalar(30, 30, 220), "avatar, with the voice's energy"},
                          {&c.real, cv::Scalar(20, 20, 20), "real (dlib)"}};
  int legend_x = left + 10;
  for (const Curve& cu : curves) {
    const auto z = standardised(*cu.v);
    for (std::size_t i = 1; i < z.size(); ++i)
      if (std::isfinite(z[i - 1]) && std::isfinite(z[i]))
        cv::line(img, {x_of(c.times[i - 1]), y_of(z[i - 1])}, {x_of(c.times[i]), y_of(z[i])}, cu.colour, 2, cv::LINE_AA);
    int baseline = 0;
    const int text_w = cv::getTextSize(cu.name, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &baseline).width;
    cv::line(img, {legend_x, 18}, {legend_x + 30, 18}, cu.colour, 3);
    cv::putText(img, cu.name, {legend_x + 36, 23}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0));
    legend_x += 36 + text_w + 24;
  }
  cv::putText(img, title, {left, h - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0));
  return cv::imwrite(path, img);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"persona_lip_sync_real_eval: the avatar's mouth from audio against real talking faces (GRID clips)"};
  std::string dir;
  std::string avatar = PERSONA_REFERENCE_HEAD;
  std::string phoneme_map = PERSONA_PHONEME_MAP;
  std::string plot_path, plot_clip, report_path;
  bench::RealClipSetup setup;
  app.add_option("--dir", dir, "a folder with transcripts.tsv (id<TAB>script) and <id>.mpg")->required();
  app.add_option("--avatar", avatar, "the head to measure on")->capture_default_str();
  app.add_option("--phoneme-map", phoneme_map, "the matrix M")->capture_default_str();
  app.add_option("--plot", plot_path, "draw one clip's curves (standardised) into this PNG");
  app.add_option("--plot-clip", plot_clip, "the clip to draw (default: the first)");
  app.add_option("--report", report_path, "write the markdown table here too");
  app.add_option("--jaw-per-db", setup.energy.jaw_per_db)->capture_default_str();
  app.add_option("--lips-per-db", setup.energy.lips_per_db)->capture_default_str();
  app.add_option("--jaw-per-semitone", setup.energy.jaw_per_semitone)->capture_default_str();
  app.add_option("--lips-per-semitone", setup.energy.lips_per_semitone)->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  auto clips = bench::read_clip_list(std::filesystem::path(dir) / "transcripts.tsv");
  auto gauge = bench::MouthGauge::load(avatar);
  auto map = animation::load_phoneme_map(phoneme_map);
  auto speech = SpeechEngine::create();
  auto detector = make_dlib_landmark_detector();
  for (const Error* e : {clips ? nullptr : &clips.error(), gauge ? nullptr : &gauge.error(), map ? nullptr : &map.error(),
                         speech ? nullptr : &speech.error(), detector ? nullptr : &detector.error()})
    if (e) {
      log::error("{}", e->describe());
      return e->code == ErrorCode::not_found ? 3 : 1;
    }
  setup.speech = &*speech;
  setup.detector = detector->get();
  setup.gauge = &*gauge;
  setup.map = &*map;

  std::string table =
      "| clip | frames | loudness (RMS) | phones only | with the voice's energy |\n|---|---|---|---|---|\n";
  double sum[3] = {0, 0, 0};
  int n = 0;
  char line[256];
  for (const auto& [id, script] : *clips) {
    const auto video = std::filesystem::path(dir) / (id + ".mpg");
    auto c = bench::measure_real_clip(video, script, setup);
    if (!c) {
      log::error("{}: {}", id, c.error().describe());
      return 1;
    }
    const double r[3] = {bench::pearson(c->real, c->loudness), bench::pearson(c->real, c->phones_only),
                         bench::pearson(c->real, c->energy)};
    for (int i = 0; i < 3; ++i) sum[i] += r[i];
    ++n;
    std::snprintf(line, sizeof line, "| %s | %zu | %.3f | %.3f | %.3f |\n", id.c_str(), c->times.size(), r[0], r[1], r[2]);
    table += line;
    if (!plot_path.empty() && (plot_clip.empty() ? n == 1 : plot_clip == id)) {
      std::snprintf(line, sizeof line, "%s \"%s\": r loudness %.2f, phones only %.2f, with energy %.2f", id.c_str(),
                    script.c_str(), r[0], r[1], r[2]);
      if (!plot(*c, line, plot_path)) {
        log::error("cannot write {}", plot_path);
        return 1;
      }
    }
  }
  if (n == 0) {
    log::error("no clips in {}", dir);
    return 1;
  }
  std::snprintf(line, sizeof line, "| mean | | %.3f | %.3f | %.3f |\n", sum[0] / n, sum[1] / n, sum[2] / n);
  table += line;
  std::fputs(table.c_str(), stdout);
  if (!report_path.empty()) std::ofstream(report_path) << table;
  return 0;
}
