#include "nn/model_archive.hpp"

#include <filesystem>

#include "agronav/error.hpp"
#include "agronav/image_io.hpp"

namespace agronav {
namespace {
constexpr int64_t kFormatVersion = 1;
}  // namespace

ModelArchiveWriter::ModelArchiveWriter(const std::string& kind) {
  Put("agronav_model", kind);
  Put("format_version", kFormatVersion);
}

void ModelArchiveWriter::Put(const std::string& key, const std::string& value) { archive_.write(key, c10::IValue(value)); }
void ModelArchiveWriter::Put(const std::string& key, int64_t value) { archive_.write(key, c10::IValue(value)); }

void ModelArchiveWriter::PutWeights(const torch::nn::Module& module) {
  torch::NoGradGuard no_grad;
  for (const auto& p : module.named_parameters())
    archive_.write("weights/" + p.key(), p.value().detach().to(torch::kHalf).contiguous(), /*is_buffer=*/true);
  for (const auto& b : module.named_buffers())
    archive_.write("weights/" + b.key(), b.value().detach().contiguous(), /*is_buffer=*/true);
}

void ModelArchiveWriter::Save(const std::string& path) {
  const std::string partial = path + ".partial";
  try {
    archive_.save_to(partial);
  } catch (const c10::Error& e) {
    throw OutputError(path + ": cannot write model (" + e.what_without_backtrace() + ")");
  }
  CommitPartial(partial, path);
}

ModelArchiveReader::ModelArchiveReader(const std::string& path, const std::string& kind) : path_(path), kind_(kind) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such model file");
  try {
    archive_.load_from(path);
  } catch (const c10::Error&) {
    throw InputError(path + ": not a readable model file (corrupt, truncated or another format)");
  }
  if (const std::string stored = String("agronav_model"); stored != kind)
    throw InputError(path + ": an agronav " + stored + " model, but not a " + kind + " model");
  if (const int64_t version = Int("format_version"); version != kFormatVersion)
    throw InputError(path + ": model format version " + std::to_string(version) + ", this build reads " +
                     std::to_string(kFormatVersion));
}

c10::IValue ModelArchiveReader::Read(const std::string& key) {
  c10::IValue value;
  if (!archive_.try_read(key, value)) throw InputError(path_ + ": not an agronav " + kind_ + " model (no '" + key + "')");
  return value;
}

bool ModelArchiveReader::Has(const std::string& key) {
  c10::IValue value;
  return archive_.try_read(key, value);
}

std::string ModelArchiveReader::String(const std::string& key) {
  const c10::IValue value = Read(key);
  if (!value.isString()) throw InputError(path_ + ": '" + key + "' is not a string");
  return value.toStringRef();
}

int64_t ModelArchiveReader::Int(const std::string& key) {
  const c10::IValue value = Read(key);
  if (!value.isInt()) throw InputError(path_ + ": '" + key + "' is not an integer");
  return value.toInt();
}

void ModelArchiveReader::LoadWeights(torch::nn::Module& module) {
  torch::NoGradGuard no_grad;
  auto load = [&](const std::string& name, torch::Tensor& target) {
    torch::Tensor stored;
    try {
      archive_.read("weights/" + name, stored, /*is_buffer=*/true);
    } catch (const c10::Error&) {
      throw InputError(path_ + ": weight '" + name + "' missing (file of another architecture version?)");
    }
    if (stored.sizes() != target.sizes())
      throw InputError(path_ + ": weight '" + name + "' has shape " + c10::str(stored.sizes()) + ", the network needs " +
                       c10::str(target.sizes()));
    target.copy_(stored.to(target.dtype()));
  };
  for (auto& p : module.named_parameters()) load(p.key(), p.value());
  for (auto& b : module.named_buffers()) load(b.key(), b.value());
}

}  // namespace agronav
