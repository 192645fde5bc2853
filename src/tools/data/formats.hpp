// Internal: the registry of data set formats behind OpenSegDataset and
// OpenLineDataset; one entry per format in segmentation_formats.cpp and
// line_formats.cpp.
#pragma once

#include <memory>

#include "agronav/tools/datasets.hpp"

namespace agronav::data {

std::unique_ptr<SegDataset> OpenSegFormat(const DatasetSpec& spec);
std::unique_ptr<LineDataset> OpenLineFormat(const DatasetSpec& spec);

}  // namespace agronav::data
