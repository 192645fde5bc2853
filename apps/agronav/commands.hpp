// The agronav subcommands. Each Add*Command registers its flags on `app` and
// sets `exit_code` when it runs; all logic lives in the library.
#pragma once

#include <CLI/CLI.hpp>

namespace agronav::cli {

void AddRunCommand(CLI::App& app, int& exit_code);
void AddDemoCommand(CLI::App& app, int& exit_code);
void AddEvalCommand(CLI::App& app, int& exit_code);
void AddDataCommand(CLI::App& app, int& exit_code);
void AddSynthCommand(CLI::App& app, int& exit_code);
void AddTrainCommand(CLI::App& app, int& exit_code);
void AddBenchCommand(CLI::App& app, int& exit_code);
void AddPseudoLabelCommand(CLI::App& app, int& exit_code);
void AddQuantizeCommand(CLI::App& app, int& exit_code);

// --threads, shared by every command that computes.
void AddThreadsFlag(CLI::App& command, int& threads);
// --precision fp32|bf16|int8 into `precision` (left empty when not given).
void AddPrecisionFlag(CLI::App& command, std::string& precision);

}  // namespace agronav::cli
