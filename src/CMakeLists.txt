# The agronav library: public headers in include/agronav, one folder per capability.
add_library(agronav
  core/classes.cpp
  core/contact_sheet.cpp
  core/cpu_isa.cpp
  core/geometry.cpp
  core/image_io.cpp
  core/memory.cpp
  core/model_archive.cpp
  core/operator_profile.cpp
  core/precision.cpp
  core/progress.cpp
  core/threading.cpp
  core/video_writer.cpp
  data/dataset_spec.cpp
  data/line_formats.cpp
  data/paired_dataset.cpp
  data/segmentation_formats.cpp
  eval/centerline_metrics.cpp
  eval/evaluation.cpp
  eval/predictors.cpp
  eval/line_metrics.cpp
  eval/segmentation_metrics.cpp
  seg/excess_green.cpp
  seg/learned_segmenter.cpp
  seg/model_file.cpp
  seg/pseudo_label.cpp
  seg/seg_benchmark.cpp
  seg/nn/clamp_in_place.cpp
  seg/nn/activation.cpp
  seg/nn/add_resized.cpp
  seg/nn/argmax_of_resized.cpp
  seg/nn/bilinear_taps.cpp
  seg/nn/channel_mean.cpp
  seg/nn/classified_up_step.cpp
  seg/nn/depthwise_nhwc.cpp
  seg/nn/excitation_scale.cpp
  seg/nn/hrnet.cpp
  seg/nn/inference_convolution.cpp
  seg/nn/int8_weights.cpp
  seg/nn/kernel_route.cpp
  seg/nn/layers.cpp
  seg/nn/lraspp.cpp
  seg/nn/quantized_map.cpp
  seg/nn/mobilenetv3.cpp
  seg/nn/networks.cpp
  seg/nn/packed_int8_weights.cpp
  seg/nn/resnest.cpp
  seg/nn/segformer.cpp
  seg/overlay.cpp
  fused/fused_model.cpp
  fused/fused_model_file.cpp
  fused/nn/fused_network.cpp
  lines/crop_rows.cpp
  lines/hough_space.cpp
  lines/learned_line_detector.cpp
  lines/line_benchmark.cpp
  lines/line_model_file.cpp
  lines/nn/deep_hough.cpp
  lines/nn/line_backbones.cpp
  lines/nn/line_network.cpp
  lines/vanishing_point.cpp
  nav/ground_steering.cpp
  nav/lane.cpp
  nav/row_curve.cpp
  pipeline/annotate.cpp
  pipeline/frame_source.cpp
  pipeline/pipeline.cpp
  pipeline/pipeline_benchmark.cpp
  pipeline/pipeline_config.cpp
  pipeline/results.cpp
  pipeline/runner.cpp
  synth/camera.cpp
  synth/demo_inputs.cpp
  synth/field_render.cpp
  synth/objects.cpp
  synth/scene_sampler.cpp
  synth/synth_writer.cpp
  train/fused_augment.cpp
  train/fused_train_config.cpp
  train/fused_trainer.cpp
  train/line_train_config.cpp
  train/line_trainer.cpp
  train/seg_augment.cpp
  train/seg_train_config.cpp
  train/seg_trainer.cpp
  train/training_log.cpp
  train/training_loop.cpp
  train/weight_average.cpp
)
add_library(agronav::agronav ALIAS agronav)
# The depthwise loop is auto-vectorized; -O3 lets GCC unroll and vectorize it fully.
set_source_files_properties(seg/nn/depthwise_nhwc.cpp PROPERTIES COMPILE_OPTIONS "-O3")
# -O3's unroll-and-jam pairs the label pass's class loop and leaves the
# pair scalar: 2x slower than its vectorized select.
set_source_files_properties(seg/nn/argmax_of_resized.cpp PROPERTIES COMPILE_OPTIONS "-fno-loop-unroll-and-jam")
# The Hough voting loops vectorize at -O3; no FMA contraction, so table ties round as the reference's.
set_source_files_properties(lines/nn/deep_hough.cpp PROPERTIES COMPILE_OPTIONS "-O3;-ffp-contract=off")
# The torch-free geometry is bit-exact to its references (numpy, the DHT's
# Python): no FMA contraction, which aarch64's baseline would otherwise do
# (x86-64's has no FMA). Measured: RescaleLine one pixel off under qemu.
get_target_property(agronav_sources agronav SOURCES)
foreach(source IN LISTS agronav_sources)
  if(source MATCHES "^(core|nav|eval|lines|pipeline)/" AND NOT source MATCHES "/nn/")
    set_property(SOURCE ${source} APPEND PROPERTY COMPILE_OPTIONS "-ffp-contract=off")
  endif()
endforeach()
target_include_directories(agronav PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${DNNL_INCLUDE_DIR})
# at::parallel_for is a header template over OpenMP (libtorch's backend): a
# file built without OpenMP runs its "parallel" loops on one thread.
target_link_libraries(agronav
  PUBLIC ${OpenCV_LIBS}
  PRIVATE ${TORCH_LIBRARIES} ${DNNL_LIBRARY} nlohmann_json::nlohmann_json yaml-cpp fmt::fmt Threads::Threads OpenMP::OpenMP_CXX)
