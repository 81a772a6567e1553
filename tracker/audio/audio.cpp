// Audio files in through libsndfile, resampled to 16 kHz mono with soxr, block by block.
#include "persona/tracker/audio.h"

#include <sndfile.h>
#include <soxr.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "persona/core/log.h"

namespace persona {
namespace {

constexpr std::size_t kBlockFrames = 16384;

struct SndfileCloser {
  void operator()(SNDFILE* f) const { sf_close(f); }
};
struct SoxrDeleter {
  void operator()(soxr_t s) const { soxr_delete(s); }
};
using SoxrPtr = std::unique_ptr<std::remove_pointer_t<soxr_t>, SoxrDeleter>;

std::string format_name(int format) {
  SF_FORMAT_INFO info{};
  info.format = format & SF_FORMAT_TYPEMASK;
  if (sf_command(nullptr, SFC_GET_FORMAT_INFO, &info, sizeof(info)) == 0 && info.name) return info.name;
  return "unknown";
}

// Streams mono blocks through the resampler into `out`.
class Converter {
 public:
  Converter(int rate, std::vector<float>& out) : rate_(rate), out_(out) {
    if (rate_ != kSpeechRate) {
      soxr_error_t err = nullptr;
      soxr_quality_spec_t q = soxr_quality_spec(SOXR_HQ, 0);
      soxr_io_spec_t io = soxr_io_spec(SOXR_FLOAT32_I, SOXR_FLOAT32_I);
      soxr_.reset(soxr_create(rate_, kSpeechRate, 1, &err, &io, &q, nullptr));
      if (err || !soxr_) fail(ErrorCode::internal, std::string("soxr: ") + (err ? err : "create failed"));
      buf_.resize(static_cast<std::size_t>(std::ceil(kBlockFrames * double(kSpeechRate) / rate_)) + 64);
    }
  }
  void push(const float* mono, std::size_t n) {
    if (!soxr_) {
      out_.insert(out_.end(), mono, mono + n);
      return;
    }
    run(mono, n);
  }
  void finish() {
    if (soxr_) run(nullptr, 0);  // flush the filter's tail
  }

 private:
  void run(const float* in, std::size_t n) {
    // With in == nullptr soxr drains; it may need several calls.
    for (;;) {
      std::size_t used = 0, made = 0;
      soxr_error_t err = soxr_process(soxr_.get(), in, n, &used, buf_.data(), buf_.size(), &made);
      if (err) fail(ErrorCode::internal, std::string("soxr: ") + err);
      out_.insert(out_.end(), buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(made));
      if (in) {
        in += used;
        n -= used;
        if (n == 0 && made < buf_.size()) return;
      } else if (made == 0) {
        return;
      }
    }
  }
  int rate_;
  std::vector<float>& out_;
  SoxrPtr soxr_;
  std::vector<float> buf_;
};

void fit_length(AudioClip& clip) {
  // The resampler's output length can differ by a sample or two from the exact ratio; pin it.
  auto want = static_cast<std::size_t>(std::llround(clip.source_duration * kSpeechRate));
  clip.samples.resize(want, 0.0f);
}

}  // namespace

std::vector<std::int16_t> AudioClip::to_int16(std::size_t begin, std::size_t end) const {
  end = std::min(end, samples.size());
  begin = std::min(begin, end);
  std::vector<std::int16_t> out(end - begin);
  for (std::size_t i = begin; i < end; ++i) {
    float v = std::clamp(samples[i], -1.0f, 1.0f) * 32767.0f;
    out[i - begin] = static_cast<std::int16_t>(std::lrint(v));
  }
  return out;
}

namespace {

// Opens an audio file for reading with every check its header allows (what load_audio and
// audio_file_duration both need); throws persona::Exception with what and where.
std::unique_ptr<SNDFILE, SndfileCloser> open_audio_file(const std::filesystem::path& path, SF_INFO& info) {
  const std::string where = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail(ErrorCode::not_found, "no such audio file", where);
  if (std::filesystem::is_directory(path, ec)) fail(ErrorCode::invalid_argument, "is a folder, not an audio file", where);
  auto size = std::filesystem::file_size(path, ec);
  if (ec) fail(ErrorCode::io, "cannot read file size: " + ec.message(), where);
  if (size == 0) fail(ErrorCode::invalid_data, "the file is empty", where);
  info = SF_INFO{};
  std::unique_ptr<SNDFILE, SndfileCloser> file(sf_open(path.c_str(), SFM_READ, &info));
  if (!file)
    fail(ErrorCode::invalid_data, std::string("not a readable audio file (WAV, FLAC, Ogg ...): ") + sf_strerror(nullptr), where);
  if (info.channels <= 0 || info.samplerate <= 0) fail(ErrorCode::invalid_data, "bad channel count or rate", where);
  if (info.frames <= 0) fail(ErrorCode::invalid_data, "the file holds no samples", where);
  if (info.samplerate < 4000 || info.samplerate > 768000)
    fail(ErrorCode::unsupported, "sample rate " + std::to_string(info.samplerate) + " Hz is out of range", where);
  return file;
}

}  // namespace

Result<double> audio_file_duration(const std::filesystem::path& path) {
  return capture([&] {
    SF_INFO info;
    open_audio_file(path, info);
    return double(info.frames) / double(info.samplerate);
  });
}

Result<AudioClip> load_audio(const std::filesystem::path& path) {
  return capture([&]() -> AudioClip {
    const std::string where = path.string();
    SF_INFO info;
    auto file = open_audio_file(path, info);
    // Scale integer files to [-1, 1) and float files as they are.
    sf_command(file.get(), SFC_SET_NORM_FLOAT, nullptr, SF_TRUE);

    AudioClip clip;
    clip.source_rate = info.samplerate;
    clip.source_channels = info.channels;
    clip.source_format = format_name(info.format);
    clip.samples.reserve(static_cast<std::size_t>(
        double(info.frames) * kSpeechRate / info.samplerate + 1024));

    Converter conv(info.samplerate, clip.samples);
    const auto ch = static_cast<std::size_t>(info.channels);
    std::vector<float> block(kBlockFrames * ch), mono(kBlockFrames);
    sf_count_t total = 0;
    bool clipped = false;
    for (;;) {
      sf_count_t got = sf_readf_float(file.get(), block.data(), static_cast<sf_count_t>(kBlockFrames));
      if (got <= 0) break;
      for (sf_count_t i = 0; i < got; ++i) {
        float s = 0.0f;
        for (std::size_t c = 0; c < ch; ++c) s += block[static_cast<std::size_t>(i) * ch + c];
        s /= static_cast<float>(ch);
        if (!std::isfinite(s)) s = 0.0f;
        if (std::fabs(s) > 1.0f) clipped = true;
        mono[static_cast<std::size_t>(i)] = s;
      }
      conv.push(mono.data(), static_cast<std::size_t>(got));
      total += got;
    }
    conv.finish();
    if (total == 0) fail(ErrorCode::invalid_data, "no samples could be read (truncated file?)", where);
    if (total < info.frames) {
      log::warn("{}: header promises {} frames, only {} could be read (truncated file); using what is there",
                where, info.frames, total);
    }
    clip.source_duration = static_cast<double>(total) / info.samplerate;
    fit_length(clip);
    if (clipped) log::warn("{}: float samples beyond [-1, 1]; they will be clipped for decoding", where);
    log::debug("{}: {} Hz, {} ch, {} ({}), {:.2f} s", where, info.samplerate, info.channels, clip.source_format,
               format_name(info.format & SF_FORMAT_SUBMASK), clip.source_duration);
    return clip;
  });
}

Result<AudioClip> convert_audio(std::span<const float> interleaved, int rate, int channels) {
  return capture([&]() -> AudioClip {
    if (rate < 4000 || rate > 768000) fail(ErrorCode::invalid_argument, "sample rate out of range");
    if (channels <= 0) fail(ErrorCode::invalid_argument, "channel count must be positive");
    const auto ch = static_cast<std::size_t>(channels);
    if (interleaved.size() % ch != 0) fail(ErrorCode::invalid_argument, "sample count is not a multiple of the channels");
    const std::size_t frames = interleaved.size() / ch;
    if (frames == 0) fail(ErrorCode::invalid_data, "no samples");
    AudioClip clip;
    clip.source_rate = rate;
    clip.source_channels = channels;
    clip.source_format = "memory";
    Converter conv(rate, clip.samples);
    std::vector<float> mono(kBlockFrames);
    for (std::size_t f0 = 0; f0 < frames; f0 += kBlockFrames) {
      std::size_t n = std::min(kBlockFrames, frames - f0);
      for (std::size_t i = 0; i < n; ++i) {
        float s = 0.0f;
        for (std::size_t c = 0; c < ch; ++c) s += interleaved[(f0 + i) * ch + c];
        s /= static_cast<float>(ch);
        mono[i] = std::isfinite(s) ? s : 0.0f;
      }
      conv.push(mono.data(), n);
    }
    conv.finish();
    clip.source_duration = static_cast<double>(frames) / rate;
    fit_length(clip);
    return clip;
  });
}

Result<void> save_wav(const std::filesystem::path& path, std::span<const float> mono, int rate) {
  SF_INFO info{};
  info.samplerate = rate;
  info.channels = 1;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  std::unique_ptr<SNDFILE, SndfileCloser> file(sf_open(path.c_str(), SFM_WRITE, &info));
  if (!file) return Error{ErrorCode::io, std::string("cannot write: ") + sf_strerror(nullptr), path.string()};
  const auto n = static_cast<sf_count_t>(mono.size());
  if (sf_write_float(file.get(), mono.data(), n) != n) return Error{ErrorCode::io, "short write", path.string()};
  return {};
}

}  // namespace persona
