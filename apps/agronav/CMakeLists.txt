# The agronav program: run in the program itself, on agronav alone (no torch
# until a learned model is loaded); every other command in the module
# agronav_cli_tools (on agronav_tools), which main() opens for them.
add_library(agronav_cli_flags STATIC command_flags.cpp interrupts.cpp)
set_target_properties(agronav_cli_flags PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(agronav_cli_flags PUBLIC agronav CLI11::CLI11 PRIVATE fmt::fmt)

add_executable(agronav_cli main.cpp command_run.cpp)
set_target_properties(agronav_cli PROPERTIES OUTPUT_NAME agronav RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(agronav_cli PRIVATE agronav_cli_flags agronav CLI11::CLI11 fmt::fmt ${CMAKE_DL_LIBS})

add_library(agronav_cli_tools MODULE
  tool_commands.cpp
  command_demo.cpp
  command_eval.cpp
  command_data.cpp
  command_synth.cpp
  command_sim.cpp
  command_train.cpp
  command_bench.cpp
  command_pseudo_label.cpp
  command_adapt.cpp
  command_quantize.cpp
  command_export.cpp
)
target_link_libraries(agronav_cli_tools PRIVATE agronav_cli_flags agronav_tools CLI11::CLI11 fmt::fmt)
# The program opens it by name: it must be built (and installed) with it.
add_dependencies(agronav_cli agronav_cli_tools)
# bench pipeline's default input: real field frames (CRDLD) beside the checkout.
target_compile_definitions(agronav_cli_tools PRIVATE AGRONAV_DEFAULT_FIELD_FRAMES="${PROJECT_SOURCE_DIR}/../shared/data/crdld-train/image")
