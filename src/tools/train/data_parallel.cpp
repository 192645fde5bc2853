#include "tools/train/data_parallel.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>

#include <fmt/format.h>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include "agronav/error.hpp"

namespace agronav {
namespace {

constexpr int64_t kBucketBytes = int64_t(8) << 20;  // gradients summed per message

// An environment variable as an integer in [lowest, highest], or `fallback` when unset.
int IntegerFromEnvironment(const char* name, int fallback, int lowest, int highest) {
  const char* text = std::getenv(name);
  if (!text || !*text) return fallback;
  char* end = nullptr;
  const long value = std::strtol(text, &end, 10);
  if (*end != '\0' || value < lowest || value > highest)
    throw ConfigError(fmt::format("{}={}: must be an integer in [{}, {}]", name, text, lowest, highest));
  return static_cast<int>(value);
}

std::chrono::milliseconds Milliseconds(double seconds) {
  return std::chrono::milliseconds(static_cast<int64_t>(seconds * 1000));
}

// The network device this rank talks through: GLOO_SOCKET_IFNAME's
// interface where it is set (as in PyTorch), the loopback for a group on
// this machine, else the address this machine's hostname resolves to.
std::shared_ptr<::gloo::transport::Device> GlooDevice(const std::string& master_addr) {
  if (const char* interface = std::getenv("GLOO_SOCKET_IFNAME"); interface && *interface)
    return c10d::ProcessGroupGloo::createDeviceForInterface(interface);
  if (master_addr == "127.0.0.1" || master_addr == "localhost")
    return c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1");
  return c10d::ProcessGroupGloo::createDefaultDevice();
}

}  // namespace

DataParallel DataParallelFromEnvironment() {
  DataParallel d;
  d.world_size = IntegerFromEnvironment("WORLD_SIZE", 1, 1, 4096);
  d.rank = IntegerFromEnvironment("RANK", 0, 0, d.world_size - 1);
  if (const char* addr = std::getenv("MASTER_ADDR"); addr && *addr) d.master_addr = addr;
  d.master_port = IntegerFromEnvironment("MASTER_PORT", d.master_port, 1, 65535);
  return d;
}

LossTerm CrossEntropyTerm(const torch::Tensor& logits, const torch::Tensor& labels, const torch::Tensor& class_weights,
                          int64_t ignore, double weight) {
  auto options = torch::nn::functional::CrossEntropyFuncOptions().ignore_index(ignore).reduction(torch::kSum);
  if (class_weights.defined()) options.weight(class_weights);
  const torch::Tensor labelled = labels != ignore;
  const double count = class_weights.defined()
                           ? class_weights.index({labels.masked_select(labelled)}).sum().item<double>()
                           : labelled.sum().item<double>();
  return {torch::nn::functional::cross_entropy(logits, labels, options), count, weight};
}

struct DataParallelGroup::Connection {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
};

DataParallelGroup::DataParallelGroup(const DataParallel& options) : options_(options) {
  if (options.world_size < 1) throw ConfigError(fmt::format("world size {}: must be at least 1", options.world_size));
  if (options.rank < 0 || options.rank >= options.world_size)
    throw ConfigError(fmt::format("rank {}: must be in [0, {}) for a world of {}", options.rank, options.world_size,
                                  options.world_size));
  if (options.master_port < 1 || options.master_port > 65535)
    throw ConfigError(fmt::format("master port {}: must be in [1, 65535]", options.master_port));
  if (!(options.timeout_s > 0)) throw ConfigError(fmt::format("group timeout {} s: must be positive", options.timeout_s));
  if (!distributed()) return;
  connection_ = std::make_unique<Connection>();
  try {
    c10d::TCPStoreOptions store;
    store.port = static_cast<std::uint16_t>(options.master_port);
    store.isServer = options.rank == 0;
    store.numWorkers = options.world_size;
    store.waitWorkers = true;
    store.timeout = Milliseconds(options.timeout_s);
    connection_->store = c10::make_intrusive<c10d::TCPStore>(options.master_addr, store);
    auto gloo = c10d::ProcessGroupGloo::Options::create(Milliseconds(options.timeout_s));
    gloo->devices.push_back(GlooDevice(options.master_addr));
    gloo->threads = 1;  // the collectives run one at a time, in the trainer's order
    connection_->group =
        c10::make_intrusive<c10d::ProcessGroupGloo>(connection_->store, options.rank, options.world_size, gloo);
  } catch (const std::exception& e) {
    throw Error(fmt::format("data-parallel training: rank {} of {} could not join the group at {}:{} within {} s: {}",
                            options.rank, options.world_size, options.master_addr, options.master_port,
                            options.timeout_s, e.what()));
  }
}

DataParallelGroup::~DataParallelGroup() = default;

template <class Collective>
void DataParallelGroup::Run(const char* what, const Collective& collective) const {
  try {
    collective(*connection_->group)->wait();
  } catch (const std::exception& e) {
    throw Error(fmt::format("data-parallel training: rank {} of {}: {} failed (another rank stopped, or waited more "
                            "than {} s): {}",
                            rank(), world_size(), what, options_.timeout_s, e.what()));
  }
}

BatchShard DataParallelGroup::ShardOf(int batch_size) const {
  if (batch_size % world_size() != 0)
    throw ConfigError(fmt::format("batch_size {}: must divide by the world size {} (each rank makes an equal shard)",
                                  batch_size, world_size()));
  const int count = batch_size / world_size();
  return {rank() * count, count};
}

void DataParallelGroup::Sum(torch::Tensor& t) const {
  if (!distributed()) return;
  std::vector<torch::Tensor> tensors{t};
  Run("a sum", [&](c10d::ProcessGroupGloo& g) { return g.allreduce(tensors); });
}

double DataParallelGroup::Sum(double value) const {
  torch::Tensor t = torch::tensor({value}, torch::kDouble);
  Sum(t);
  return t.item<double>();
}

torch::Tensor DataParallelGroup::Loss(const std::vector<LossTerm>& terms) const {
  torch::Tensor counts = torch::empty({static_cast<int64_t>(terms.size())}, torch::kDouble);
  for (size_t i = 0; i < terms.size(); ++i) counts[static_cast<int64_t>(i)] = terms[i].count;
  Sum(counts);
  torch::Tensor loss;
  for (size_t i = 0; i < terms.size(); ++i) {
    const double count = counts[static_cast<int64_t>(i)].item<double>();
    if (count <= 0) continue;
    const torch::Tensor part = terms[i].sum * (terms[i].weight / count);
    loss = loss.defined() ? loss + part : part;
  }
  return loss;
}

void DataParallelGroup::SumGradients(const std::vector<torch::Tensor>& parameters) const {
  if (!distributed()) return;
  // Buckets of contiguous parameters, flattened into one buffer each.
  size_t begin = 0;
  while (begin < parameters.size()) {
    size_t end = begin;
    int64_t bytes = 0;
    std::vector<torch::Tensor> grads;
    while (end < parameters.size() && (end == begin || bytes < kBucketBytes)) {
      torch::Tensor p = parameters[end++];
      if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
      grads.push_back(p.grad());
      bytes += p.numel() * static_cast<int64_t>(p.element_size());
    }
    std::vector<torch::Tensor> flat;
    for (const torch::Tensor& g : grads) flat.push_back(g.reshape({-1}));
    torch::Tensor bucket = torch::cat(flat);
    Sum(bucket);
    int64_t offset = 0;
    for (torch::Tensor& g : grads) {
      g.copy_(bucket.narrow(0, offset, g.numel()).view_as(g));
      offset += g.numel();
    }
    begin = end;
  }
}

std::string DataParallelGroup::Broadcast(const std::string& bytes) const {
  if (!distributed()) return bytes;
  torch::Tensor size = torch::tensor({static_cast<int64_t>(bytes.size())}, torch::kLong);
  std::vector<torch::Tensor> sizes{size};
  Run("a broadcast", [&](c10d::ProcessGroupGloo& g) { return g.broadcast(sizes); });
  torch::Tensor data = torch::empty({size.item<int64_t>()}, torch::kUInt8);
  if (leader()) std::memcpy(data.data_ptr(), bytes.data(), bytes.size());
  std::vector<torch::Tensor> payload{data};
  Run("a broadcast", [&](c10d::ProcessGroupGloo& g) { return g.broadcast(payload); });
  return std::string(reinterpret_cast<const char*>(data.data_ptr()), static_cast<size_t>(data.numel()));
}

}  // namespace agronav
