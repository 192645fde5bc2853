add_executable(agronav_bench kernels_bench.cpp pipeline_bench.cpp synth_bench.cpp)
# kernels_bench reaches into src/ for the inference kernels.
target_link_libraries(agronav_bench PRIVATE agronav benchmark::benchmark benchmark::benchmark_main ${TORCH_LIBRARIES})
set_target_properties(agronav_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
