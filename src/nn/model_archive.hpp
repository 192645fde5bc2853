// Internal: the model file shared by every trained network. A torch archive
// holding agronav_model = <kind>, format_version, the kind's own fields
// (strings and integers) and weights/<name>: parameters as fp16, buffers as
// stored, so that a file is half the size of its fp32 weights.
#pragma once

#include <cstdint>
#include <string>

#include <torch/torch.h>

namespace agronav {

class ModelArchiveWriter {
 public:
  explicit ModelArchiveWriter(const std::string& kind);
  void Put(const std::string& key, const std::string& value);
  void Put(const std::string& key, int64_t value);
  void PutWeights(const torch::nn::Module& module);
  // Writes atomically (a partial file, then a rename). Throws OutputError.
  void Save(const std::string& path);

 private:
  torch::serialize::OutputArchive archive_;
};

// Every problem (missing, unreadable, truncated, another kind or version, a
// missing field or weight, a wrong shape) is an InputError naming the file.
class ModelArchiveReader {
 public:
  ModelArchiveReader(const std::string& path, const std::string& kind);
  bool Has(const std::string& key);  // for optional fields
  std::string String(const std::string& key);
  int64_t Int(const std::string& key);
  // Fills every parameter and buffer of `module` from the file.
  void LoadWeights(torch::nn::Module& module);
  const std::string& path() const { return path_; }

 private:
  c10::IValue Read(const std::string& key);
  std::string path_, kind_;
  torch::serialize::InputArchive archive_;
};

}  // namespace agronav
