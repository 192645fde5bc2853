#include "agronav/error.hpp"
#include "agronav/tools/datasets.hpp"
#include "tools/data/formats.hpp"

namespace agronav {

DatasetSpec ParseDatasetSpec(const std::string& spec) {
  const auto first = spec.find(':');
  if (first == std::string::npos || first == 0 || first + 1 == spec.size())
    throw ConfigError("data set '" + spec + "': expected KIND:PATH[:SPLIT], e.g. crdld:../shared/data/crdld-train:val");
  DatasetSpec out{spec.substr(0, first), spec.substr(first + 1), ""};
  // A split is a plain word after the last colon (paths may hold colons too).
  const auto last = out.path.rfind(':');
  if (last != std::string::npos && out.path.find('/', last) == std::string::npos) {
    out.split = out.path.substr(last + 1);
    out.path = out.path.substr(0, last);
  }
  while (out.path.size() > 1 && out.path.back() == '/') out.path.pop_back();
  return out;
}

std::unique_ptr<SegDataset> OpenSegDataset(const DatasetSpec& spec) { return data::OpenSegFormat(spec); }
std::unique_ptr<LineDataset> OpenLineDataset(const DatasetSpec& spec) { return data::OpenLineFormat(spec); }

}  // namespace agronav
