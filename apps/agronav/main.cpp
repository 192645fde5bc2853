// agronav: crop-row navigation from one RGB camera.
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "agronav/error.hpp"
#include "agronav/process.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  try {
    agronav::SetUpProcess({});  // before any tensor exists; each command sets its --threads
  } catch (const agronav::Error& e) {
    std::fprintf(stderr, "agronav: error: %s\n", e.what());
    return 2;
  }
  CLI::App app{"agronav: crop-row navigation from one RGB camera (segmentation, semantic lines, centerline)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "agronav 0.1.0");
  int exit_code = 0;
  agronav::cli::AddRunCommand(app, exit_code);
  agronav::cli::AddDemoCommand(app, exit_code);
  agronav::cli::AddEvalCommand(app, exit_code);
  agronav::cli::AddDataCommand(app, exit_code);
  agronav::cli::AddSynthCommand(app, exit_code);
  agronav::cli::AddSimCommand(app, exit_code);
  agronav::cli::AddTrainCommand(app, exit_code);
  agronav::cli::AddBenchCommand(app, exit_code);
  agronav::cli::AddPseudoLabelCommand(app, exit_code);
  agronav::cli::AddQuantizeCommand(app, exit_code);
  agronav::cli::AddExportCommand(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // app.exit prints the message (or the help); any bad command line is exit code 2.
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const agronav::Error& e) {
    std::fprintf(stderr, "agronav: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    // Only the first line: libtorch appends a stack trace to its messages.
    const std::string message = e.what();
    std::fprintf(stderr, "agronav: internal error: %s\n", message.substr(0, message.find('\n')).c_str());
    return 3;
  }
  return exit_code;
}
