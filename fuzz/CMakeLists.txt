# libFuzzer harnesses, one per kind of outside data (issue 20). Built only
# with clang and AGRONAV_FUZZ=ON (scripts/fuzz.sh configures build-fuzz/):
# the whole project is compiled with -fsanitize=fuzzer-no-link (coverage for
# the fuzzer) and, with AGRONAV_SANITIZE, ASan and UBSan.
set(AGRONAV_FUZZ_TARGETS run_config train_config model_file line_files cvat_labelmap label_masks jsonl image video)
foreach(name ${AGRONAV_FUZZ_TARGETS})
  add_executable(fuzz_${name} ${name}_fuzz.cpp)
  target_link_libraries(fuzz_${name} PRIVATE agronav_tools opencv_imgcodecs)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endforeach()
target_link_libraries(fuzz_model_file PRIVATE ${TORCH_LIBRARIES})  # the model files' headers are libtorch's
add_custom_target(fuzzers)
foreach(name ${AGRONAV_FUZZ_TARGETS})
  add_dependencies(fuzzers fuzz_${name})
endforeach()
