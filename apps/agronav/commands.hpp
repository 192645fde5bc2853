// The agronav subcommands. Each Add*Command registers its flags on `app` and
// sets `exit_code` when it runs; all logic lives in the library. run is in
// the program itself; the others in the module libagronav_cli_tools.so
// (tool_commands.cpp), which the program opens for them.
#pragma once

#include <atomic>

#include <CLI/CLI.hpp>

#include "agronav/precision.hpp"

namespace agronav::cli {

void AddRunCommand(CLI::App& app, int& exit_code);
void AddDemoCommand(CLI::App& app, int& exit_code);
void AddEvalCommand(CLI::App& app, int& exit_code);
void AddDataCommand(CLI::App& app, int& exit_code);
void AddSynthCommand(CLI::App& app, int& exit_code);
void AddSimCommand(CLI::App& app, int& exit_code);
void AddTrainCommand(CLI::App& app, int& exit_code);
void AddBenchCommand(CLI::App& app, int& exit_code);
void AddPseudoLabelCommand(CLI::App& app, int& exit_code);
void AddAdaptCommand(CLI::App& app, int& exit_code);
void AddQuantizeCommand(CLI::App& app, int& exit_code);
void AddExportCommand(CLI::App& app, int& exit_code);

// The module's one entry point: adds every command but run.
using AddToolCommandsFunction = void(CLI::App& app, int& exit_code);
constexpr const char* kToolCommandsModule = "libagronav_cli_tools.so";
constexpr const char* kAddToolCommandsSymbol = "agronav_add_tool_commands";

// --threads, shared by every command that computes.
void AddThreadsFlag(CLI::App& command, int& threads);
// --method, --model and --line-kind of the commands that run the pipeline
// (each left empty when not given, so that a config's value stands).
void AddMethodFlags(CLI::App& command, std::string& method, std::string& model, std::string& line_kind);
// --precision fp32|bf16|int8 into `precision` (left empty when not given).
void AddPrecisionFlag(CLI::App& command, std::string& precision);
// The precision this CPU runs for `requested` (PrecisionThisCpuRuns), with
// its one-line notice on stderr when it differs.
Precision RunnablePrecision(Precision requested);

// Ctrl-C and SIGTERM as a request, from now on: the flag is set and a long
// command ends at its next safe point (a camera run after its frame, a
// training run after a checkpoint that --resume continues from); a second
// signal ends the process at once.
const std::atomic<bool>* CatchInterrupts();
// The exit code of a command that ended at such a request (128 + SIGINT, as a shell reports it).
constexpr int kInterruptedExitCode = 130;

}  // namespace agronav::cli
