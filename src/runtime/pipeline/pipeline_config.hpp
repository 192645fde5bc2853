// Internal: the pipeline's keys read from a YAML section, for the loaders of
// configs that hold more (the navigator's tracking section).
#pragma once

#include <string>

#include "agronav/pipeline.hpp"
#include "core/yaml_section.hpp"

namespace agronav {

// Reads every pipeline key and section of `top` (unknown keys inside the
// pipeline's sections throw) and validates; `top` itself is left for the
// caller's RejectUnknown. Errors name `path`.
PipelineOptions ReadPipelineOptions(Section& top, const std::string& path);

}  // namespace agronav
