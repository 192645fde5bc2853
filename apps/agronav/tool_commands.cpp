// The commands other than run, in a module of their own (they need the tools
// and so libtorch): main() opens it for any command but run, which keeps the
// classical method free of torch.
#include "commands.hpp"

extern "C" void agronav_add_tool_commands(CLI::App& app, int& exit_code) {
  using namespace agronav::cli;
  AddDemoCommand(app, exit_code);
  AddEvalCommand(app, exit_code);
  AddDataCommand(app, exit_code);
  AddSynthCommand(app, exit_code);
  AddSimCommand(app, exit_code);
  AddTrainCommand(app, exit_code);
  AddBenchCommand(app, exit_code);
  AddPseudoLabelCommand(app, exit_code);
  AddAdaptCommand(app, exit_code);
  AddQuantizeCommand(app, exit_code);
  AddExportCommand(app, exit_code);
}
