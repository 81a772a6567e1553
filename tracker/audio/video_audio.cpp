// A video file's own audio track: demuxed by libavformat, decoded by libavcodec, converted to
// interleaved float at its own rate by libswresample, down-mixed and resampled like any audio file
// (convert_audio), so that a track and the same samples in a WAV file give the same clip.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/opt.h>
#include <libswresample/swresample.h>
}

#include "persona/core/log.h"
#include "persona/tracker/audio.h"

namespace persona {
namespace {

struct InputCloser {
  void operator()(AVFormatContext* c) const { avformat_close_input(&c); }
};
struct CodecCloser {
  void operator()(AVCodecContext* c) const { avcodec_free_context(&c); }
};
struct PacketFree {
  void operator()(AVPacket* p) const { av_packet_free(&p); }
};
struct FrameFree {
  void operator()(AVFrame* f) const { av_frame_free(&f); }
};
struct SwrFree {
  void operator()(SwrContext* s) const { swr_free(&s); }
};

std::string av_message(int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, buf, sizeof buf);
  return buf;
}

// Decoded frames as interleaved float at the stream's rate and channel count (convert_audio down-mixes
// and resamples them as load_audio does a file's). The converter is made from the first frame and again
// whenever the decoder changes its format or layout mid-stream; rate and channel count must stay.
class SampleCollector {
 public:
  explicit SampleCollector(const std::string& where) : where_(where) {}
  ~SampleCollector() { av_channel_layout_uninit(&layout_); }
  SampleCollector(const SampleCollector&) = delete;
  SampleCollector& operator=(const SampleCollector&) = delete;

  void add(const AVFrame& frame) {
    if (frame.nb_samples <= 0) return;
    if (rate_ == 0) rate_ = frame.sample_rate;
    if (frame.sample_rate != rate_) fail(ErrorCode::unsupported, "the audio track changes its sample rate", where_);
    const int channels = frame.ch_layout.nb_channels;
    if (channels <= 0) fail(ErrorCode::invalid_data, "an audio frame without channels", where_);
    if (channels_ == 0) channels_ = channels;
    if (channels != channels_) fail(ErrorCode::unsupported, "the audio track changes its channel count", where_);
    if (!swr_ || frame.format != format_ || av_channel_layout_compare(&frame.ch_layout, &layout_) != 0) reset(frame);
    const std::size_t start = samples_.size();
    samples_.resize(start + std::size_t(frame.nb_samples) * std::size_t(channels));
    auto* out = reinterpret_cast<std::uint8_t*>(samples_.data() + start);
    const int made = swr_convert(swr_.get(), &out, frame.nb_samples, const_cast<const std::uint8_t**>(frame.extended_data),
                                 frame.nb_samples);
    if (made < 0) fail(ErrorCode::invalid_data, "audio conversion failed: " + av_message(made), where_);
    samples_.resize(start + std::size_t(made) * std::size_t(channels));
  }

  int rate() const { return rate_; }
  int channels() const { return channels_; }
  std::vector<float>& interleaved() { return samples_; }

 private:
  void reset(const AVFrame& frame) {
    av_channel_layout_uninit(&layout_);
    if (av_channel_layout_copy(&layout_, &frame.ch_layout) < 0) fail(ErrorCode::internal, "out of memory", where_);
    format_ = frame.format;
    SwrContext* swr = nullptr;
    // Same layout and rate out, interleaved float: only the sample type changes.
    int err = swr_alloc_set_opts2(&swr, &layout_, AV_SAMPLE_FMT_FLT, frame.sample_rate, &layout_,
                                  AVSampleFormat(frame.format), frame.sample_rate, 0, nullptr);
    if (err >= 0) err = swr_init(swr);
    swr_.reset(swr);
    if (err < 0) fail(ErrorCode::unsupported, "cannot convert the audio track's samples: " + av_message(err), where_);
  }

  std::string where_;
  std::unique_ptr<SwrContext, SwrFree> swr_;
  AVChannelLayout layout_{};
  int format_ = -1;
  int rate_ = 0;
  int channels_ = 0;
  std::vector<float> samples_;
};

}  // namespace

Result<AudioClip> load_video_audio(const std::filesystem::path& path) {
  return capture([&]() -> AudioClip {
    const std::string where = path.string();
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) fail(ErrorCode::not_found, "no such video file", where);
    if (std::filesystem::is_directory(path, ec)) fail(ErrorCode::invalid_argument, "is a folder, not a video file", where);
    av_log_set_level(AV_LOG_FATAL);  // failures come back as Results, not as FFmpeg's own lines

    AVFormatContext* raw = nullptr;
    if (int err = avformat_open_input(&raw, path.c_str(), nullptr, nullptr); err < 0)
      fail(ErrorCode::invalid_data, "not a readable media file: " + av_message(err), where);
    std::unique_ptr<AVFormatContext, InputCloser> input(raw);
    if (int err = avformat_find_stream_info(input.get(), nullptr); err < 0)
      fail(ErrorCode::invalid_data, "cannot read the streams: " + av_message(err), where);
    const AVCodec* codec = nullptr;
    const int index = av_find_best_stream(input.get(), AVMEDIA_TYPE_AUDIO, -1, -1, &codec, 0);
    if (index == AVERROR_STREAM_NOT_FOUND) fail(ErrorCode::not_found, "the file has no audio stream", where);
    if (index < 0 || !codec) fail(ErrorCode::unsupported, "no decoder for the audio stream: " + av_message(index), where);
    const AVStream& stream = *input->streams[index];

    std::unique_ptr<AVCodecContext, CodecCloser> decoder(avcodec_alloc_context3(codec));
    if (!decoder) fail(ErrorCode::internal, "out of memory", where);
    if (avcodec_parameters_to_context(decoder.get(), stream.codecpar) < 0 || avcodec_open2(decoder.get(), codec, nullptr) < 0)
      fail(ErrorCode::invalid_data, std::string("cannot open the ") + codec->name + " audio decoder", where);

    std::unique_ptr<AVPacket, PacketFree> packet(av_packet_alloc());
    std::unique_ptr<AVFrame, FrameFree> frame(av_frame_alloc());
    if (!packet || !frame) fail(ErrorCode::internal, "out of memory", where);
    SampleCollector collected(where);
    int bad_packets = 0;
    auto drain = [&] {
      for (;;) {
        const int got = avcodec_receive_frame(decoder.get(), frame.get());
        if (got == AVERROR(EAGAIN) || got == AVERROR_EOF) return;
        if (got < 0) {
          ++bad_packets;
          return;
        }
        collected.add(*frame);
        av_frame_unref(frame.get());
      }
    };
    bool truncated = false;
    for (;;) {
      const int read = av_read_frame(input.get(), packet.get());
      if (read == AVERROR_EOF) break;
      if (read < 0) {
        truncated = true;
        break;
      }
      if (packet->stream_index == index) {
        // A packet that does not decode is skipped: the rest of the track still counts.
        if (avcodec_send_packet(decoder.get(), packet.get()) < 0) ++bad_packets;
        drain();
      }
      av_packet_unref(packet.get());
    }
    avcodec_send_packet(decoder.get(), nullptr);
    drain();
    std::vector<float>& samples = collected.interleaved();
    if (samples.empty()) fail(ErrorCode::invalid_data, "the audio stream holds no samples that decode (corrupt?)", where);
    if (truncated || bad_packets > 0)
      log::warn("{}: the audio track is damaged ({} packets did not decode{}); using what decodes", where, bad_packets,
                truncated ? ", the file ends early" : "");

    // Time 0 is the video stream's start (frame times count from it).
    const int video = av_find_best_stream(input.get(), AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
    double offset_s = 0.0;
    if (video >= 0 && stream.start_time != AV_NOPTS_VALUE && input->streams[video]->start_time != AV_NOPTS_VALUE)
      offset_s = double(stream.start_time) * av_q2d(stream.time_base) -
                 double(input->streams[video]->start_time) * av_q2d(input->streams[video]->time_base);
    // Whole sample frames (all channels) in or out.
    const auto shift = static_cast<std::ptrdiff_t>(std::llround(offset_s * collected.rate())) * collected.channels();
    if (shift > 0) samples.insert(samples.begin(), std::size_t(shift), 0.0f);
    if (shift < 0)
      samples.erase(samples.begin(), samples.begin() + std::min<std::ptrdiff_t>(-shift, std::ptrdiff_t(samples.size())));
    if (shift != 0) log::debug("{}: the audio track starts {:.3f} s after the video", where, offset_s);
    if (samples.empty()) fail(ErrorCode::invalid_data, "the audio track ends before the video starts", where);

    auto clip = convert_audio(samples, collected.rate(), collected.channels());
    if (!clip) fail(clip.error().code, clip.error().message, where);
    clip->source_format = std::string(codec->name) + " in " + input->iformat->name;
    log::debug("{}: audio track {} Hz, {} ch, {}, {:.2f} s", where, clip->source_rate, clip->source_channels,
               clip->source_format, clip->source_duration);
    return std::move(*clip);
  });
}

}  // namespace persona
