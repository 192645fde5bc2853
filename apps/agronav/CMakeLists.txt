add_executable(agronav_cli
  main.cpp
  command_run.cpp
  command_demo.cpp
  command_eval.cpp
  command_data.cpp
  command_synth.cpp
  command_sim.cpp
  command_train.cpp
  command_bench.cpp
  command_pseudo_label.cpp
  command_quantize.cpp
  command_export.cpp
)
set_target_properties(agronav_cli PROPERTIES OUTPUT_NAME agronav RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(agronav_cli PRIVATE agronav_tools CLI11::CLI11 fmt::fmt)
# bench pipeline's default input: real field frames (CRDLD) beside the checkout.
target_compile_definitions(agronav_cli PRIVATE AGRONAV_DEFAULT_FIELD_FRAMES="${PROJECT_SOURCE_DIR}/../shared/data/crdld-train/image")
