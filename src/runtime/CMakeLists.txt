# agronav: the models (segmentation, lines, fused) and the pipeline over them.
agronav_library(agronav agronav
  fused/fused_model.cpp
  fused/fused_model_file.cpp
  fused/nn/fused_network.cpp
  lines/learned_line_detector.cpp
  lines/line_model_file.cpp
  lines/nn/deep_hough.cpp
  lines/nn/line_backbones.cpp
  lines/nn/line_network.cpp
  navigator/navigator.cpp
  navigator/navigator_config.cpp
  pipeline/annotate.cpp
  pipeline/pipeline.cpp
  pipeline/pipeline_config.cpp
  pipeline/results.cpp
  pipeline/run_report.cpp
  pipeline/runner.cpp
  seg/learned_segmenter.cpp
  seg/model_file.cpp
  seg/nn/hrnet.cpp
  seg/nn/lraspp.cpp
  seg/nn/mobilenetv3.cpp
  seg/nn/networks.cpp
  seg/nn/resnest.cpp
  seg/nn/segformer.cpp
)
# The Hough voting loops vectorize at -O3; no FMA contraction, so table ties round as the reference's.
set_source_files_properties(lines/nn/deep_hough.cpp PROPERTIES COMPILE_OPTIONS "-O3;-ffp-contract=off")
agronav_exact_arithmetic(lines/learned_line_detector.cpp lines/line_model_file.cpp pipeline/annotate.cpp
                         pipeline/pipeline.cpp pipeline/pipeline_config.cpp pipeline/results.cpp pipeline/runner.cpp)
target_link_libraries(agronav
  PUBLIC agronav_core agronav_nn
  PRIVATE ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json yaml-cpp fmt::fmt OpenMP::OpenMP_CXX)
