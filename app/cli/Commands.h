#pragma once

#include <CLI/CLI.hpp>
#include <functional>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/eval/Tune.h"

namespace peduncle::cli {

/// Exit codes of the command line: 0 success, 1 usage error, 2 bad input (see the README).
enum ExitCode : int { kExitOk = 0, kExitUsage = 1, kExitBadInput = 2 };

/// Each subcommand registers itself on the app and sets `run` when it is chosen.
using Runner = std::function<int()>;

void addInfoCommand(CLI::App& app, Runner& run);
void addConvertCommand(CLI::App& app, Runner& run);
void addFeaturesCommand(CLI::App& app, Runner& run);
void addTrainCommand(CLI::App& app, Runner& run);
void addPredictCommand(CLI::App& app, Runner& run);
void addEvaluateCommand(CLI::App& app, Runner& run);
void addGenerateCommand(CLI::App& app, Runner& run);
void addStatsCommand(CLI::App& app, Runner& run);
void addTuneCommand(CLI::App& app, Runner& run);
void addReproduceCommand(CLI::App& app, Runner& run);
void addCutposeCommand(CLI::App& app, Runner& run);

/// Prints "peduncle: MESSAGE" to stderr and returns kExitBadInput.
int failInput(const std::string& message);
/// The error's message, plus what the command line offers for its remedy; exit 2.
int failInput(const core::Error& error);

}  // namespace peduncle::cli
