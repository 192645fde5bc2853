# Unit tests mirror src/; the end-to-end tests drive the agronav binary.
include(GoogleTest)

# agronav_core's tests link agronav_core alone: no torch.
add_executable(agronav_core_tests
  core/camera_test.cpp
  core/classes_test.cpp
  core/cpu_isa_test.cpp
  core/frame_source_test.cpp
  core/live_source_test.cpp
  core/geometry_test.cpp
  core/hough_space_test.cpp
  core/image_io_test.cpp
  core/memory_test.cpp
  core/overlay_test.cpp
  core/process_test.cpp
  core/progress_test.cpp
  core/threading_test.cpp
  core/video_writer_test.cpp
  core/report/html_report_test.cpp
  core/classical/crop_rows_test.cpp
  core/classical/row_lattice_test.cpp
  core/classical/structure_rows_test.cpp
  core/classical/excess_green_test.cpp
  core/classical/vanishing_point_test.cpp
  core/nav/ground_steering_test.cpp
  core/nav/horizon_test.cpp
  core/nav/lane_test.cpp
  core/nav/lane_tracker_test.cpp
  core/nav/row_curve_test.cpp
  core/nav/stops_test.cpp
)
target_link_libraries(agronav_core_tests PRIVATE agronav_core GTest::gtest GTest::gtest_main GTest::gmock)

# agronav_nn's: the layers, the oneDNN convolutions and every kernel on every route.
add_executable(agronav_nn_tests
  nn/inference_convolution_test.cpp
  nn/layers_test.cpp
  nn/packed_int8_weights_test.cpp
  nn/sharded_dropout_test.cpp
  nn/synchronized_batch_norm_test.cpp
  nn/torch_threads_test.cpp
  nn/kernels/add_resized_test.cpp
  nn/kernels/argmax_of_resized_test.cpp
  nn/kernels/guided_filter_test.cpp
  nn/kernels/channel_mean_test.cpp
  nn/kernels/clamp_in_place_test.cpp
  nn/kernels/classified_up_step_test.cpp
  nn/kernels/depthwise_nhwc_test.cpp
  nn/kernels/excitation_scale_test.cpp
  nn/kernels/int8_weights_test.cpp
  nn/kernels/quantized_map_test.cpp
)
# The network internals are torch's: the tests use libtorch and oneDNN too.
target_link_libraries(agronav_nn_tests PRIVATE agronav_nn GTest::gtest GTest::gtest_main GTest::gmock
                      ${TORCH_LIBRARIES} ${DNNL_LIBRARY})

# agronav alone (no agronav_models linked): the classical pipeline without
# torch in the process, and the learned models brought in by their Load.
add_executable(agronav_runtime_tests runtime/learned_models_test.cpp)
target_link_libraries(agronav_runtime_tests PRIVATE agronav GTest::gtest GTest::gtest_main GTest::gmock)
add_dependencies(agronav_runtime_tests agronav_models)

# The models and the pipeline, and the tools (the shipped models are
# measured with the evaluation, the runner fed with synthetic videos).
add_executable(agronav_tests
  models/fused/fused_network_test.cpp
  models/fused/shipped_fused_model_test.cpp
  models/lines/shipped_line_model_test.cpp
  runtime/navigator/navigator_test.cpp
  models/lines/line_batch_test.cpp
  models/lines/nn/deep_hough_test.cpp
  models/lines/nn/line_network_test.cpp
  runtime/pipeline/annotate_test.cpp
  runtime/pipeline/pipeline_config_test.cpp
  runtime/pipeline/pipeline_threads_test.cpp
  runtime/pipeline/pipeline_structure_test.cpp
  runtime/pipeline/recent_timings_test.cpp
  runtime/pipeline/steadiness_meter_test.cpp
  runtime/pipeline/run_report_test.cpp
  runtime/pipeline/runner_test.cpp
  models/seg/shipped_model_test.cpp
  models/seg/nn/lraspp_reference_test.cpp
  models/seg/nn/mobilenetv3_test.cpp
  models/seg/nn/networks_test.cpp
  tools/bench/operator_profile_test.cpp
  tools/data/contact_sheet_test.cpp
  tools/export/torchscript_export_test.cpp
  tools/data/datasets_test.cpp
  tools/data/pseudo_label_test.cpp
  tools/data/pseudo_rows_test.cpp
  tools/adapt/adaptation_test.cpp
  tools/eval/evaluation_test.cpp
  tools/eval/metrics_test.cpp
  tools/synth/rendered_rows_test.cpp
  tools/synth/synth_test.cpp
  tools/synth/field_kinds_test.cpp
  tools/synth/texture_bank_test.cpp
  tools/sim/field_simulation_test.cpp
  tools/train/data_parallel_test.cpp
  tools/train/fused_blend_test.cpp
  tools/train/fused_training_test.cpp
  tools/train/line_training_test.cpp
  tools/train/seg_training_test.cpp
  tools/train/weight_average_test.cpp
)
# The network and training tests reach into src/ for the internals; the
# data-parallel test starts the CLI as the processes of a group (cross-built,
# under the toolchain's emulator: qemu-aarch64-static).
list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " agronav_emulator)
string(STRIP "${agronav_emulator} $<TARGET_FILE:agronav_cli>" agronav_cli_command)
target_compile_definitions(agronav_tests PRIVATE AGRONAV_BINARY="${agronav_cli_command}")
add_dependencies(agronav_tests agronav_cli)
target_link_libraries(agronav_tests PRIVATE agronav_tools GTest::gtest GTest::gtest_main GTest::gmock fmt::fmt
                      nlohmann_json::nlohmann_json ${TORCH_LIBRARIES} ${DNNL_LIBRARY})
foreach(tests agronav_core_tests agronav_nn_tests agronav_runtime_tests agronav_tests)
  target_include_directories(${tests} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${tests} PRIVATE
    AGRONAV_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
    AGRONAV_TEST_TMP="${PROJECT_BINARY_DIR}/test-tmp"
    AGRONAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(CMAKE_CROSSCOMPILING)
    # Under an emulator, each binary runs once (loading libtorch takes seconds).
    add_test(NAME ${tests} COMMAND ${tests})
  else()
    gtest_discover_tests(${tests} DISCOVERY_TIMEOUT 60)
  endif()
endforeach()
# The layering holds: agronav_core, agronav and the program need no torch,
# oneDNN or OpenMP (nor the libraries that do); the classical run loads none.
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME agronav_core.links_without_torch
           COMMAND ${CMAKE_COMMAND}
                   -DFILES=$<TARGET_FILE:agronav_core>;$<TARGET_FILE:agronav_core_tests>;$<TARGET_FILE:agronav>;$<TARGET_FILE:agronav_cli>;$<TARGET_FILE:agronav_runtime_tests>
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_torch.cmake)
  add_test(NAME agronav_cli.classical_run_loads_no_torch
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/classical_run_without_torch_test.sh $<TARGET_FILE:agronav_cli>
                   ${PROJECT_SOURCE_DIR}/../shared/data/crdld-train/image ${PROJECT_BINARY_DIR}/test-tmp/classical-run)
  set_tests_properties(agronav_cli.classical_run_loads_no_torch PROPERTIES TIMEOUT 300 LABELS e2e)
endif()
# x86: the same binary on the lower routes (AGRONAV_ISA, and the same limit for
# libtorch and oneDNN, as ConfigureCpuIsa sets it), so that an AVX-512 machine
# also runs what an AVX2-only or a plain x86-64 CPU runs: the route switch,
# the precisions, the oneDNN convolutions, the networks and the shipped
# models. The kernels run every route in every process (KernelRouteTest).
set(AGRONAV_CORE_ROUTE_TESTS "CpuIsa.*:Precision.*:VanishingPoint.*:RowCurve.*:SetUpProcess.*")
set(AGRONAV_NN_ROUTE_TESTS "InferenceConvolution.*")
set(AGRONAV_ROUTE_TESTS "Seg/EveryArchitecture.*:FusedNetwork.*:FusedModelFile.*:ShippedModel.*:Pipeline.*")
foreach(route avx2 portable)
  if(NOT CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
    break()
  endif()
  if(route STREQUAL avx2)
    set(limits "AGRONAV_ISA=avx2;ONEDNN_MAX_CPU_ISA=AVX2;ATEN_CPU_CAPABILITY=avx2")
  else()
    set(limits "AGRONAV_ISA=portable;ONEDNN_MAX_CPU_ISA=SSE41;ATEN_CPU_CAPABILITY=default")
  endif()
  add_test(NAME agronav_core_tests.${route}_route COMMAND agronav_core_tests --gtest_filter=${AGRONAV_CORE_ROUTE_TESTS})
  add_test(NAME agronav_nn_tests.${route}_route COMMAND agronav_nn_tests --gtest_filter=${AGRONAV_NN_ROUTE_TESTS})
  add_test(NAME agronav_tests.${route}_route COMMAND agronav_tests --gtest_filter=${AGRONAV_ROUTE_TESTS})
  set_tests_properties(agronav_core_tests.${route}_route agronav_nn_tests.${route}_route agronav_tests.${route}_route
                       PROPERTIES ENVIRONMENT "${limits}")
endforeach()

# End to end: the CLI on real field images, a video made here, and bad input.
add_executable(agronav_e2e_tests e2e/cli_test.cpp)
target_link_libraries(agronav_e2e_tests PRIVATE agronav_tools GTest::gtest GTest::gtest_main GTest::gmock nlohmann_json::nlohmann_json)
target_compile_definitions(agronav_e2e_tests PRIVATE
  AGRONAV_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
  AGRONAV_TEST_TMP="${PROJECT_BINARY_DIR}/test-tmp"
  AGRONAV_BINARY="${agronav_cli_command}"
  AGRONAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(agronav_e2e_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(agronav_e2e_tests agronav_cli)
gtest_discover_tests(agronav_e2e_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS e2e TIMEOUT 600)

# The reports of run and eval in a real browser (skipped without chromium).
add_test(NAME agronav_reports.in_chromium
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/report_in_chromium_test.sh $<TARGET_FILE:agronav_cli>
                 ${CMAKE_CURRENT_SOURCE_DIR}/e2e/report_in_chromium.py)
set_tests_properties(agronav_reports.in_chromium PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS e2e)

# The ROS node (where ROS is installed): its parts, then the node itself
# against a real roscore fed real field frames.
if(AGRONAV_ROS_FOUND)
  add_executable(agronav_ros_tests ros/node_parts_test.cpp)
  target_link_libraries(agronav_ros_tests PRIVATE agronav_ros_parts GTest::gtest GTest::gtest_main GTest::gmock)
  target_include_directories(agronav_ros_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(agronav_ros_tests PRIVATE AGRONAV_TEST_TMP="${PROJECT_BINARY_DIR}/test-tmp"
                             AGRONAV_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
  gtest_discover_tests(agronav_ros_tests DISCOVERY_TIMEOUT 60)
  add_executable(agronav_ros_check ros/frame_publisher_check.cpp)
  target_link_libraries(agronav_ros_check PRIVATE PkgConfig::ROS nlohmann_json::nlohmann_json opencv_imgcodecs opencv_core)
  add_test(NAME agronav_ros.against_roscore
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros/ros_node_test.sh $<TARGET_FILE:agronav_ros>
                   $<TARGET_FILE:agronav_ros_check> ${PROJECT_SOURCE_DIR}/../shared/data/crdld-train/image)
  set_tests_properties(agronav_ros.against_roscore PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS e2e)
endif()
