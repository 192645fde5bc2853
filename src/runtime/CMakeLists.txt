# agronav: the pipeline, the navigator over it and the learned models'
# interfaces, without torch: the models' networks are in agronav_models
# (src/models/), which the first Load of a learned model brings in
# (learned_models.hpp), so that the classical method runs without libtorch.
agronav_library(agronav agronav
  learned_models.cpp
  navigator/navigator.cpp
  navigator/navigator_config.cpp
  pipeline/annotate.cpp
  pipeline/pipeline.cpp
  pipeline/pipeline_config.cpp
  pipeline/results.cpp
  pipeline/run_report.cpp
  pipeline/runner.cpp
  pipeline/steadiness_meter.cpp
)
agronav_exact_arithmetic(pipeline/annotate.cpp pipeline/pipeline.cpp pipeline/pipeline_config.cpp pipeline/results.cpp
                         pipeline/runner.cpp pipeline/steadiness_meter.cpp)
target_link_libraries(agronav
  PUBLIC agronav_core
  PRIVATE nlohmann_json::nlohmann_json yaml-cpp fmt::fmt ${CMAKE_DL_LIBS})
