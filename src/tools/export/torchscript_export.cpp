#include "agronav/tools/model_export.hpp"

#include <filesystem>

#include <torch/csrc/jit/api/module.h>
#include <torch/csrc/jit/frontend/tracer.h>

#include "agronav/error.hpp"
#include "models/fused/fused_model_file.hpp"
#include "models/lines/nn/line_network.hpp"

namespace agronav {

// Traced from the network's training form in evaluation mode (the inference
// form's oneDNN and raw kernels are invisible to the tracer; the DHT traces
// as an index_add: deep_hough.hpp), its weights frozen into the graph.
void ExportTorchScript(const std::string& fused_model_path, const std::string& output_path) {
  FusedModelFile model = LoadFusedModel(fused_model_path);
  nn::FusedNetworkImpl& network = *model.network;
  network.eval();
  for (torch::Tensor& p : network.parameters()) p.set_requires_grad(false);
  const ImageSize input = model.info.input;

  torch::jit::Module module("__torch__.agronav.FusedNavigation");
  const auto forward = [&](torch::jit::Stack in) -> torch::jit::Stack {
    namespace F = torch::nn::functional;
    const torch::Tensor rgb = F::interpolate(
        in.at(0).toTensor(),
        F::InterpolateFuncOptions().size(std::vector<int64_t>{input.height, input.width}).mode(torch::kBilinear).align_corners(false));
    const nn::FusedOutputs out = network.forward(nn::NormalizeForLines(rgb * 255.0));
    return {c10::ivalue::Tuple::create({out.seg_logits, out.hough_logits})};
  };
  const torch::Tensor example = torch::rand({1, 3, input.height, input.width});
  std::shared_ptr<torch::jit::Graph> graph;
  try {
    graph = torch::jit::tracer::trace({example}, forward, [](const torch::autograd::Variable&) { return ""; },
                                      /*strict=*/false)
                .first->graph;
  } catch (const c10::Error& e) {
    throw Error(fused_model_path + ": cannot be traced for TorchScript: " + e.what_without_backtrace());
  }
  graph->insertInput(0, "self")->setType(module._ivalue()->type());
  const auto function = module._ivalue()->compilation_unit()->create_function(
      c10::QualifiedName(*module.type()->name(), "forward"), graph);
  module.type()->addMethod(function);
  // Complete or absent: written beside, then renamed.
  const std::string partial = output_path + ".partial";
  try {
    module.save(partial);
  } catch (const c10::Error& e) {
    std::filesystem::remove(partial);
    throw Error(output_path + ": cannot write the TorchScript module: " + e.what_without_backtrace());
  }
  std::error_code error;
  std::filesystem::rename(partial, output_path, error);
  if (error) throw Error(output_path + ": cannot write the TorchScript module: " + error.message());
}

}  // namespace agronav
