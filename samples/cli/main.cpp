// persona: the command-line tool. Subcommands register themselves (command.h).
#include <algorithm>
#include <map>

#include "command.h"
#include "persona/core/error.h"
#include "persona/core/log.h"

namespace persona::cli {

std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}

int exit_code_for(const Error& e) {
  return (e.code == ErrorCode::not_found) ? kMissingFile : kFailed;
}

int fail_with(const Error& e) {
  log::error("{}", e.describe());
  return exit_code_for(e);
}

}  // namespace persona::cli

int main(int argc, char** argv) {
  using namespace persona;
  CLI::App app{"persona: animates a game avatar's face from speech audio and face video, rendered with Vulkan."};
  app.require_subcommand(1);
  std::string level = "info";
  app.add_option("--log-level", level, "trace, debug, info, warn, error or off")->capture_default_str();

  auto commands = cli::registry();
  std::sort(commands.begin(), commands.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  std::map<CLI::App*, std::function<int()>> runs;
  for (auto& c : commands) {
    CLI::App* sub = app.add_subcommand(c.name, c.description);
    runs[sub] = c.setup(*sub);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? cli::kOk : cli::kUsage;
  }
  LogLevel l;
  if (!parse_log_level(level, l)) {
    log::error("unknown --log-level '{}'", level);
    return cli::kUsage;
  }
  set_log_level(l);

  for (auto& [sub, run] : runs) {
    if (sub->parsed()) {
      try {
        return run();
      } catch (const Exception& e) {
        log::error("{}", e.error().describe());
        return cli::exit_code_for(e.error());
      } catch (const std::exception& e) {
        log::error("internal error: {}", e.what());
        return cli::kFailed;
      }
    }
  }
  return cli::kUsage;
}
