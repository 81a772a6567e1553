#pragma once
// Subcommands of the `persona` tool. Each <name>_command.cpp defines one and registers it with
// PERSONA_COMMAND; main.cpp builds the CLI from the registry.
//
// Exit codes (every subcommand): 0 success, 1 the work failed (bad input data, device error),
// 2 usage error (CLI11's own), 3 a required file or model is missing.
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "persona/core/error.h"

namespace persona::cli {

enum ExitCode : int { kOk = 0, kFailed = 1, kUsage = 2, kMissingFile = 3 };

struct Command {
  std::string name;
  std::string description;
  // Adds options to `sub` and returns the function that runs the command (after parsing).
  std::function<std::function<int()>(CLI::App& sub)> setup;
};

std::vector<Command>& registry();

struct Registrar {
  explicit Registrar(Command c) { registry().push_back(std::move(c)); }
};

// Maps an Error to an exit code (not_found, e.g. a missing file or model -> kMissingFile, else kFailed).
int exit_code_for(const Error& e);
// Logs the error (what and where) and returns its exit code.
int fail_with(const Error& e);

}  // namespace persona::cli

#define PERSONA_CMD_CAT2(a, b) a##b
#define PERSONA_CMD_CAT(a, b) PERSONA_CMD_CAT2(a, b)
#define PERSONA_COMMAND(...) \
  static ::persona::cli::Registrar PERSONA_CMD_CAT(persona_command_, __LINE__){::persona::cli::Command{__VA_ARGS__}}
