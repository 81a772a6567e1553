#include "persona/core/log.h"

#include <chrono>
#include <mutex>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <spdlog/sinks/base_sink.h>
#include <spdlog/sinks/dist_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>

namespace persona {
namespace {

LogLevel from_spdlog(spdlog::level::level_enum l) {
  switch (l) {
    case spdlog::level::trace: return LogLevel::trace;
    case spdlog::level::debug: return LogLevel::debug;
    case spdlog::level::info: return LogLevel::info;
    case spdlog::level::warn: return LogLevel::warn;
    case spdlog::level::err:
    case spdlog::level::critical: return LogLevel::error;
    default: return LogLevel::off;
  }
}

spdlog::level::level_enum to_spdlog(LogLevel l) {
  switch (l) {
    case LogLevel::trace: return spdlog::level::trace;
    case LogLevel::debug: return spdlog::level::debug;
    case LogLevel::info: return spdlog::level::info;
    case LogLevel::warn: return spdlog::level::warn;
    case LogLevel::error: return spdlog::level::err;
    case LogLevel::off: return spdlog::level::off;
  }
  return spdlog::level::info;
}

// Forwards formatted messages to a host callback.
class CallbackSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  explicit CallbackSink(std::function<void(LogLevel, std::string_view)> f) : f_(std::move(f)) {}
 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    f_(from_spdlog(msg.level), std::string_view(msg.payload.data(), msg.payload.size()));
  }
  void flush_() override {}
 private:
  std::function<void(LogLevel, std::string_view)> f_;
};

std::shared_ptr<spdlog::sinks::sink> make_stderr_sink() {
  auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  sink->set_pattern("[%T.%e] [%^%l%$] %v");
  return sink;
}

// One logger for the life of the process; its output is a distributing sink whose target can be
// swapped thread-safely, so references handed out by logger() never dangle.
struct Logger {
  std::shared_ptr<spdlog::sinks::dist_sink_mt> dist = std::make_shared<spdlog::sinks::dist_sink_mt>();
  spdlog::logger logger{"persona", dist};
  Logger() {
    dist->set_sinks({make_stderr_sink()});
    logger.set_level(spdlog::level::info);
  }
};

Logger& instance() {
  static Logger l;
  return l;
}

}  // namespace

void set_log_level(LogLevel level) { instance().logger.set_level(to_spdlog(level)); }

bool log_enabled(LogLevel level) { return level != LogLevel::off && instance().logger.should_log(to_spdlog(level)); }

void log_message(LogLevel level, std::string_view message) {
  instance().logger.log(to_spdlog(level), spdlog::string_view_t(message.data(), message.size()));
}

void set_log_sink(std::function<void(LogLevel, std::string_view)> sink) {
  if (sink) {
    instance().dist->set_sinks({std::make_shared<CallbackSink>(std::move(sink))});
  } else {
    instance().dist->set_sinks({make_stderr_sink()});
  }
}

bool parse_log_level(std::string_view name, LogLevel& out) {
  static constexpr std::pair<std::string_view, LogLevel> kNames[] = {
      {"trace", LogLevel::trace}, {"debug", LogLevel::debug}, {"info", LogLevel::info},
      {"warn", LogLevel::warn},   {"error", LogLevel::error}, {"off", LogLevel::off}};
  for (auto [n, l] : kNames) {
    if (n == name) {
      out = l;
      return true;
    }
  }
  return false;
}

Progress::Progress(std::string_view what, std::size_t total, double min_interval_s)
    : what_(what), total_(total), min_interval_s_(min_interval_s),
      start_s_(std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count()) {}

void Progress::step(std::size_t done) {
  using clock = std::chrono::steady_clock;
  double now = std::chrono::duration<double>(clock::now().time_since_epoch()).count();
  // The last step is done == total; a total that was an estimate and fell short logs throttled.
  bool edge = done == 0 || done == total_;
  if (!edge && now - last_s_ < min_interval_s_) return;
  last_s_ = now;
  const double elapsed = now - start_s_;
  if (done == 0 || done >= total_ || elapsed <= 0)
    log::info("{}: {}/{}{}", what_, done, total_, done > 0 && elapsed > 0 ? fmt::format(" in {:.1f} s", elapsed) : "");
  else
    log::info("{}: {}/{}, {:.1f} s, about {:.0f} s left", what_, done, total_, elapsed,
              elapsed / double(done) * double(total_ - done));
}

}  // namespace persona
