#pragma once
// The one logging facility. Everything in persona logs through these functions; a host can route
// the messages into its own log with set_log_sink(). Backed by spdlog, which only log.cpp includes:
// its header costs every file that logs seconds of compile time; fmt's core is enough to format.
#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <utility>

#include <fmt/core.h>

namespace persona {

enum class LogLevel { trace, debug, info, warn, error, off };

void set_log_level(LogLevel level);
// Whether a message at `level` would be written (to skip work whose only use is a log line).
bool log_enabled(LogLevel level);
// Writes one formatted message at `level` (the log:: functions below format and call this).
void log_message(LogLevel level, std::string_view message);
// Route every message to `sink` instead of stderr (nullptr restores stderr). Thread-safe.
void set_log_sink(std::function<void(LogLevel, std::string_view)> sink);
// Parses "trace|debug|info|warn|error|off"; returns false on an unknown name.
bool parse_log_level(std::string_view name, LogLevel& out);

namespace log {
template <class... A> void write(LogLevel level, fmt::format_string<A...> f, A&&... a) {
  if (log_enabled(level)) log_message(level, fmt::vformat(f, fmt::make_format_args(a...)));
}
template <class... A> void trace(fmt::format_string<A...> f, A&&... a) { write(LogLevel::trace, f, std::forward<A>(a)...); }
template <class... A> void debug(fmt::format_string<A...> f, A&&... a) { write(LogLevel::debug, f, std::forward<A>(a)...); }
template <class... A> void info(fmt::format_string<A...> f, A&&... a) { write(LogLevel::info, f, std::forward<A>(a)...); }
template <class... A> void warn(fmt::format_string<A...> f, A&&... a) { write(LogLevel::warn, f, std::forward<A>(a)...); }
template <class... A> void error(fmt::format_string<A...> f, A&&... a) { write(LogLevel::error, f, std::forward<A>(a)...); }
}  // namespace log

// Progress of long work ("aligning 3/12 utterances"): one line per step at info level, throttled
// so that a long loop logs at most every `min_interval_s` seconds, always the first and last step;
// past the first step, with the time since construction and an estimate of the time left (at the
// mean rate so far).
class Progress {
 public:
  Progress(std::string_view what, std::size_t total, double min_interval_s = 1.0);
  void step(std::size_t done);
 private:
  std::string what_;
  std::size_t total_;
  double min_interval_s_;
  double last_s_ = -1e9;
  double start_s_ = 0;
};

}  // namespace persona
