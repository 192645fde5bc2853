add_executable(agronav_bench pipeline_bench.cpp synth_bench.cpp)
target_link_libraries(agronav_bench PRIVATE agronav benchmark::benchmark benchmark::benchmark_main)
set_target_properties(agronav_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
