# Unit tests mirror src/; the end-to-end tests drive the agronav binary.
include(GoogleTest)

add_executable(agronav_tests
  core/geometry_test.cpp
  core/classes_test.cpp
  core/contact_sheet_test.cpp
  core/cpu_isa_test.cpp
  core/image_io_test.cpp
  core/memory_test.cpp
  core/operator_profile_test.cpp
  core/progress_test.cpp
  data_formats/datasets_test.cpp
  eval/evaluation_test.cpp
  eval/metrics_test.cpp
  fused/fused_network_test.cpp
  fused/shipped_fused_model_test.cpp
  seg/overlay_test.cpp
  seg/excess_green_test.cpp
  lines/crop_rows_test.cpp
  lines/hough_space_test.cpp
  lines/nn/deep_hough_test.cpp
  lines/nn/line_network_test.cpp
  lines/shipped_line_model_test.cpp
  lines/vanishing_point_test.cpp
  nav/lane_test.cpp
  nav/row_curve_test.cpp
  pipeline/frame_source_test.cpp
  pipeline/pipeline_config_test.cpp
  pipeline/runner_test.cpp
  seg/clamp_in_place_test.cpp
  seg/add_resized_test.cpp
  seg/argmax_of_resized_test.cpp
  seg/channel_mean_test.cpp
  seg/classified_up_step_test.cpp
  seg/inference_convolution_test.cpp
  seg/int8_weights_test.cpp
  seg/layers_test.cpp
  seg/lraspp_reference_test.cpp
  seg/depthwise_nhwc_test.cpp
  seg/excitation_scale_test.cpp
  seg/networks_test.cpp
  seg/packed_int8_weights_test.cpp
  seg/pseudo_label_test.cpp
  seg/quantized_map_test.cpp
  seg/shipped_model_test.cpp
  synth/camera_test.cpp
  synth/synth_test.cpp
  train/fused_training_test.cpp
  train/line_training_test.cpp
  train/seg_training_test.cpp
  train/weight_average_test.cpp
)
# The segmentation and training tests reach into src/ for the network internals.
target_link_libraries(agronav_tests PRIVATE agronav GTest::gtest GTest::gtest_main GTest::gmock nlohmann_json::nlohmann_json
                      ${TORCH_LIBRARIES})
target_compile_definitions(agronav_tests PRIVATE
  AGRONAV_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
  AGRONAV_TEST_TMP="${PROJECT_BINARY_DIR}/test-tmp"
  AGRONAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(CMAKE_CROSSCOMPILING)
  # Under an emulator, each binary runs once (loading libtorch takes seconds).
  add_test(NAME agronav_tests COMMAND agronav_tests)
else()
  gtest_discover_tests(agronav_tests DISCOVERY_TIMEOUT 60)
endif()
# x86: the same binary on the lower routes (AGRONAV_ISA, and the same limit for
# libtorch and oneDNN, as ConfigureCpuIsa sets it), so that an AVX-512 machine
# also runs what an AVX2-only or a plain x86-64 CPU runs: the route switch,
# the precisions, the oneDNN convolutions, the networks and the shipped
# models. The kernels run every route in every process (KernelRouteTest).
set(AGRONAV_ROUTE_TESTS "CpuIsa.*:Precision.*:InferenceConvolution.*:Seg/EveryArchitecture.*:FusedNetwork.*:FusedModelFile.*:VanishingPoint.*:RowCurve.*:ShippedModel.*:Pipeline.*")
foreach(route avx2 portable)
  if(NOT CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
    break()
  endif()
  if(route STREQUAL avx2)
    set(limits "AGRONAV_ISA=avx2;ONEDNN_MAX_CPU_ISA=AVX2;ATEN_CPU_CAPABILITY=avx2")
  else()
    set(limits "AGRONAV_ISA=portable;ONEDNN_MAX_CPU_ISA=SSE41;ATEN_CPU_CAPABILITY=default")
  endif()
  add_test(NAME agronav_tests.${route}_route COMMAND agronav_tests --gtest_filter=${AGRONAV_ROUTE_TESTS})
  set_tests_properties(agronav_tests.${route}_route PROPERTIES ENVIRONMENT "${limits}")
endforeach()

# End to end: the CLI on real field images, a video made here, and bad input.
add_executable(agronav_e2e_tests e2e/cli_test.cpp)
target_link_libraries(agronav_e2e_tests PRIVATE agronav GTest::gtest GTest::gtest_main GTest::gmock nlohmann_json::nlohmann_json)
target_compile_definitions(agronav_e2e_tests PRIVATE
  AGRONAV_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
  AGRONAV_TEST_TMP="${PROJECT_BINARY_DIR}/test-tmp"
  AGRONAV_BINARY="$<TARGET_FILE:agronav_cli>"
  AGRONAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(agronav_e2e_tests agronav_cli)
gtest_discover_tests(agronav_e2e_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS e2e TIMEOUT 600)
