# agronav_tools: data sets, evaluation, synthetic fields, training and benchmarks.
agronav_library(agronav_tools tools
  adapt/adapt_progress.cpp
  adapt/adapt_report.cpp
  adapt/adaptation.cpp
  bench/line_benchmark.cpp
  bench/operator_profile.cpp
  bench/pipeline_benchmark.cpp
  bench/seg_benchmark.cpp
  data/contact_sheet.cpp
  data/dataset_spec.cpp
  data/line_formats.cpp
  data/paired_dataset.cpp
  data/pseudo_label.cpp
  data/pseudo_rows.cpp
  data/segmentation_formats.cpp
  eval/centerline_metrics.cpp
  eval/eval_report.cpp
  eval/evaluation.cpp
  eval/line_metrics.cpp
  eval/predictors.cpp
  eval/segmentation_metrics.cpp
  export/torchscript_export.cpp
  synth/demo_inputs.cpp
  synth/field_render.cpp
  synth/objects.cpp
  synth/scene_sampler.cpp
  synth/synth_writer.cpp
  synth/texture_bank.cpp
  synth/walls.cpp
  sim/cross_track_plot.cpp
  sim/field_simulation.cpp
  sim/sim_config.cpp
  train/data_parallel.cpp
  train/fused_augment.cpp
  train/fused_blend.cpp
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
agronav_exact_arithmetic(eval/centerline_metrics.cpp eval/evaluation.cpp eval/line_metrics.cpp eval/predictors.cpp
                         eval/segmentation_metrics.cpp)
target_link_libraries(agronav_tools
  PUBLIC agronav agronav_models
  PRIVATE ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json yaml-cpp fmt::fmt Threads::Threads OpenMP::OpenMP_CXX)
# Data-parallel training: libtorch's c10d process group over Gloo (Debian's
# libtorch is built with it; its headers need USE_C10D_GLOO and libgloo).
find_library(GLOO_LIBRARY gloo REQUIRED)
set_source_files_properties(train/data_parallel.cpp PROPERTIES COMPILE_DEFINITIONS USE_C10D_GLOO)
if(AGRONAV_SANITIZE)
  # The vptr check needs the typeinfo of c10::DynamicType (c10d's and the
  # TorchScript exporter's headers), which libtorch does not export.
  set_property(SOURCE train/data_parallel.cpp export/torchscript_export.cpp APPEND PROPERTY COMPILE_OPTIONS
               -fno-sanitize=vptr)
endif()
target_link_libraries(agronav_tools PRIVATE ${GLOO_LIBRARY})
