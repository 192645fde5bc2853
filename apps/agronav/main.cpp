// agronav: crop-row navigation from one RGB camera.
#include <dlfcn.h>

#include <cstdio>
#include <cstring>
#include <string>

#include <CLI/CLI.hpp>

#include "agronav/error.hpp"
#include "agronav/process.hpp"
#include "commands.hpp"

namespace {

// Every command but run, from the tools module (commands.hpp). Found by the
// program's run path: build/lib from build/bin, lib from bin once installed.
void AddToolCommands(CLI::App& app, int& exit_code) {
  void* module = dlopen(agronav::cli::kToolCommandsModule, RTLD_LAZY | RTLD_GLOBAL);
  const char* error = module ? nullptr : dlerror();
  void* entry = module ? dlsym(module, agronav::cli::kAddToolCommandsSymbol) : nullptr;
  if (!entry)
    throw agronav::ConfigError(std::string("the commands other than run are in ") + agronav::cli::kToolCommandsModule +
                               ", which could not be loaded (" + (error ? error : "no entry point") +
                               "): install agronav whole");
  reinterpret_cast<agronav::cli::AddToolCommandsFunction*>(entry)(app, exit_code);
}

}  // namespace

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
  try {
    // `run` loads no torch where it runs the classical method (its learned
    // models load on demand); every other command needs the tools.
    if (argc < 2 || std::strcmp(argv[1], "run") != 0) AddToolCommands(app, exit_code);
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // app.exit prints the message (or the help); any bad command line is exit code 2.
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const agronav::Interrupted& e) {
    std::fprintf(stderr, "agronav: %s\n", e.what());
    return agronav::cli::kInterruptedExitCode;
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
