add_executable(agronav_bench kernels_bench.cpp pipeline_bench.cpp synth_bench.cpp)
# kernels_bench reaches into src/ for the inference kernels.
target_link_libraries(agronav_bench PRIVATE agronav_tools benchmark::benchmark benchmark::benchmark_main ${TORCH_LIBRARIES})
set_target_properties(agronav_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_include_directories(agronav_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
