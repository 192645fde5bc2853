# agronav_models: the segmentation, line and fused networks behind agronav's
# model interfaces (libtorch, oneDNN). Registers its constructors with agronav
# as it loads (learned_model_registration.cpp); agronav opens it on demand.
agronav_library(agronav_models models
  learned_model_registration.cpp
  fused/fused_model.cpp
  fused/fused_model_file.cpp
  fused/nn/fused_network.cpp
  lines/learned_line_detector.cpp
  lines/line_model_file.cpp
  lines/nn/deep_hough.cpp
  lines/nn/line_backbones.cpp
  lines/nn/line_network.cpp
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
agronav_exact_arithmetic(lines/learned_line_detector.cpp lines/line_model_file.cpp)
target_link_libraries(agronav_models
  PUBLIC agronav agronav_nn
  PRIVATE ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json yaml-cpp fmt::fmt OpenMP::OpenMP_CXX)
