#pragma once
// The one logging facility. Everything in persona logs through these functions; a host can route
// the messages into its own log with set_log_sink(). Backed by spdlog.
#include <functional>
#include <string_view>
#include <utility>

#include <spdlog/spdlog.h>

namespace persona {

enum class LogLevel { trace, debug, info, warn, error, off };

// The logger persona writes to (named "persona", to stderr by default).
spdlog::logger& logger();

void set_log_level(LogLevel level);
// Route every message to `sink` instead of stderr (nullptr restores stderr). Thread-safe.
void set_log_sink(std::function<void(LogLevel, std::string_view)> sink);
// Parses "trace|debug|info|warn|error|off"; returns false on an unknown name.
bool parse_log_level(std::string_view name, LogLevel& out);

namespace log {
template <class... A> void trace(spdlog::format_string_t<A...> f, A&&... a) { logger().trace(f, std::forward<A>(a)...); }
template <class... A> void debug(spdlog::format_string_t<A...> f, A&&... a) { logger().debug(f, std::forward<A>(a)...); }
template <class... A> void info(spdlog::format_string_t<A...> f, A&&... a) { logger().info(f, std::forward<A>(a)...); }
template <class... A> void warn(spdlog::format_string_t<A...> f, A&&... a) { logger().warn(f, std::forward<A>(a)...); }
template <class... A> void error(spdlog::format_string_t<A...> f, A&&... a) { logger().error(f, std::forward<A>(a)...); }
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
