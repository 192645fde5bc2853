// Data-parallel training: the group's arithmetic in one process, and
// `agronav train` as two processes on this machine against one.
#include "tools/train/data_parallel.hpp"

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <future>
#include <map>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "agronav/error.hpp"
#include "models/seg/model_file.hpp"
#include "test_support.hpp"
#include "tools/train/training_log.hpp"

namespace agronav {
namespace {
using ::testing::HasSubstr;

// Sets an environment variable for the scope (unset: nullptr).
class ScopedVariable {
 public:
  ScopedVariable(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    value ? setenv(name, value, 1) : unsetenv(name);
  }
  ~ScopedVariable() { old_.empty() ? unsetenv(name_) : setenv(name_, old_.c_str(), 1); }

 private:
  const char* name_;
  std::string old_;
};

TEST(DataParallel, TakesTorchrunsVariables) {
  {
    ScopedVariable world("WORLD_SIZE", nullptr), rank("RANK", nullptr), addr("MASTER_ADDR", nullptr),
        port("MASTER_PORT", nullptr);
    const DataParallel d = DataParallelFromEnvironment();
    EXPECT_EQ(d.world_size, 1);
    EXPECT_EQ(d.rank, 0);
    EXPECT_EQ(d.master_addr, "127.0.0.1");
    EXPECT_EQ(d.master_port, 29500);
  }
  ScopedVariable world("WORLD_SIZE", "3"), rank("RANK", "2"), addr("MASTER_ADDR", "10.0.0.7"),
      port("MASTER_PORT", "4242");
  const DataParallel d = DataParallelFromEnvironment();
  EXPECT_EQ(d.world_size, 3);
  EXPECT_EQ(d.rank, 2);
  EXPECT_EQ(d.master_addr, "10.0.0.7");
  EXPECT_EQ(d.master_port, 4242);
  for (const char* bad : {"3", "-1", "x"}) {
    ScopedVariable out_of_range("RANK", bad);
    try {
      DataParallelFromEnvironment();
      ADD_FAILURE() << bad;
    } catch (const ConfigError& e) {
      EXPECT_THAT(e.what(), HasSubstr("RANK=")) << bad;
    }
  }
}

// A world of one is the single-process computation: the loss is the sum of
// each term's weighted mean, the gradients and the bytes stay as they are.
TEST(DataParallelGroup, AWorldOfOneIsOneProcess) {
  const DataParallelGroup group(DataParallel{});
  EXPECT_FALSE(group.distributed());
  EXPECT_TRUE(group.leader());
  EXPECT_EQ(group.ShardOf(6).first, 0);
  EXPECT_EQ(group.ShardOf(6).count, 6);
  const torch::Tensor w = torch::tensor({1.0f, 2.0f}, torch::requires_grad());
  const torch::Tensor loss =
      group.Loss({{w.sum(), 4.0, 1.0}, {(w * w).sum(), 2.0, 0.5}, {w.sum() * 100, 0.0, 1.0}});  // the last: no count
  EXPECT_NEAR(loss.item<double>(), 3.0 / 4 + 0.5 * 5.0 / 2, 1e-6);
  EXPECT_FALSE(group.Loss({{w.sum(), 0.0, 1.0}}).defined());  // nothing to learn from
  loss.backward();
  const torch::Tensor grad = w.grad().clone();
  group.SumGradients({w});
  EXPECT_TRUE(torch::equal(w.grad(), grad));
  EXPECT_EQ(group.Broadcast("bytes"), "bytes");
  EXPECT_EQ(group.Sum(2.5), 2.5);
  EXPECT_THROW(DataParallelGroup(DataParallel{2, 2}), ConfigError);  // rank out of range
  EXPECT_THROW(DataParallelGroup(DataParallel{0, 0}), ConfigError);
}

TEST(CrossEntropyTerm, SumsTheLossAndCountsTheLabelledWeight) {
  const torch::Tensor logits = torch::randn({2, 3, 4, 5});
  torch::Tensor labels = torch::randint(0, 3, {2, 4, 5}, torch::kLong);
  labels[0][0][0] = 255;
  labels[1][3][4] = 255;
  const torch::Tensor weights = torch::tensor({1.0f, 2.0f, 0.5f});
  const LossTerm term = CrossEntropyTerm(logits, labels, weights, 255);
  const torch::Tensor mean = torch::nn::functional::cross_entropy(
      logits, labels, torch::nn::functional::CrossEntropyFuncOptions().ignore_index(255).weight(weights));
  EXPECT_NEAR(term.sum.item<double>() / term.count, mean.item<double>(), 1e-5);
  const torch::Tensor kept = labels.masked_select(labels != 255);
  EXPECT_NEAR(term.count, weights.index({kept}).sum().item<double>(), 1e-6);
  EXPECT_EQ(CrossEntropyTerm(logits, labels, {}, 255).count, 38.0);  // 40 pixels, 2 ignored
}

using Outcome = test::CliOutcome;
Outcome Agronav(const std::string& args, const std::string& environment = "") {
  return test::RunAgronav(args, environment);
}

// A TCP port nobody listens on now.
int FreePort() {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(s, reinterpret_cast<sockaddr*>(&address), sizeof address);
  socklen_t size = sizeof address;
  getsockname(s, reinterpret_cast<sockaddr*>(&address), &size);
  close(s);
  return ntohs(address.sin_port);
}

// `agronav train ARGS` as `world` processes of a group on this machine.
std::vector<Outcome> TrainAsGroup(const std::string& args, int world, const std::string& extra = "") {
  const std::string port = std::to_string(FreePort());
  std::vector<std::future<Outcome>> ranks;
  for (int r = 0; r < world; ++r)
    ranks.push_back(std::async(std::launch::async, [&, r] {
      return Agronav("train " + args + " --threads 1 --group-timeout 60 " + extra,
                     "WORLD_SIZE=" + std::to_string(world) + " RANK=" + std::to_string(r) + " MASTER_PORT=" + port);
    }));
  std::vector<Outcome> outcomes;
  for (auto& r : ranks) outcomes.push_back(r.get());
  return outcomes;
}

std::string SegConfig(const std::string& data, const std::string& out, int iterations, int batch) {
  const std::string path = out + ".yaml";
  std::ofstream(path) << "architecture: mobilenetv3-small-lraspp\nclasses: agroscapes\n"
                      << "stages: [{name: synthetic, iterations: " << iterations
                      << ", lr: 0.002, sources: [{dataset: 'agroscapes:" << data << ":train'}]}]\n"
                      << "batch_size: " << batch << "\ncrop: [96, 96]\nseed: 7\ncheckpoint_every: 2\noutput_dir: " << out
                      << "\n";
  return path;
}

// The model a seg training of SegConfig starts from (the config's seed).
SegModel StartOf() {
  torch::manual_seed(7);
  return NewSegModel("mobilenetv3-small-lraspp", ClassSet::kAgroscapes,
                     static_cast<int>(Classes(ClassSet::kAgroscapes).size()));
}

// The root of the summed squared differences of two models' parameters.
double Distance(const SegModel& a, const SegModel& b) {
  double sum = 0;
  const auto pb = b.network->named_parameters();
  for (const auto& p : a.network->named_parameters()) sum += (p.value() - pb[p.key()]).square().sum().item<double>();
  return std::sqrt(sum);
}

class TrainAsTwoProcesses : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::ScratchDir();
    const Outcome o = Agronav("synth --count 10 --out " + dir_ + "/set --preset ground --size 160x96 --seed 4");
    ASSERT_EQ(o.exit_code, 0) << o.output;
  }
  std::string dir_;
};

// Two processes, each making half of every batch, end where one process
// with the whole batch ends (the group's BatchNorm arithmetic in both):
// within float rounding, which two steps of this tiny network amplify to
// about 0.3% of how far training moved the weights (as much as one process
// differs from itself on 1 and 2 threads). Without the group's sums the
// shards would follow half batches: per-process BatchNorm alone put the
// runs 17% apart.
TEST_F(TrainAsTwoProcesses, TheWeightsEqualOneProcessWithTheSameBatch) {
  const std::string data = dir_ + "/set";
  const Outcome single = Agronav("train seg --threads 1 --synchronized-batch-norm --config " +
                                 SegConfig(data, dir_ + "/single", 2, 4));
  ASSERT_EQ(single.exit_code, 0) << single.output;
  const std::vector<Outcome> ranks = TrainAsGroup("seg --config " + SegConfig(data, dir_ + "/group", 2, 4), 2);
  for (const Outcome& o : ranks) ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_THAT(ranks[0].output, HasSubstr("last model: " + dir_ + "/group/last.agronav"));
  EXPECT_THAT(ranks[1].output, HasSubstr("(rank 1 of 2); rank 0 wrote the models"));
  const SegModel one = LoadSegModel(dir_ + "/single/last.agronav"), two = LoadSegModel(dir_ + "/group/last.agronav");
  const double moved = Distance(one, StartOf()), apart = Distance(one, two);
  EXPECT_GT(moved, 0.01);
  EXPECT_LT(apart, 0.02 * moved) << "moved " << moved;

  // A resume may change the world size: the group's first step, then one
  // process's second, end where one process's two steps do.
  const std::string resumed = SegConfig(data, dir_ + "/resumed", 2, 4);
  for (const Outcome& o : TrainAsGroup("seg --config " + resumed + " --stop-after 1", 2))
    ASSERT_EQ(o.exit_code, 0) << o.output;
  const Outcome rest = Agronav("train seg --threads 1 --synchronized-batch-norm --resume --config " + resumed);
  ASSERT_EQ(rest.exit_code, 0) << rest.output;
  EXPECT_THAT(rest.output, HasSubstr("trained 2 iterations"));
  EXPECT_LT(Distance(one, LoadSegModel(dir_ + "/resumed/last.agronav")), 0.02 * moved);
}

// The fused and the line trainers as a group: the first step's loss (the
// whole batch's) is one process's.
TEST_F(TrainAsTwoProcesses, TheFusedAndLineTrainersGiveOneProcesssLoss) {
  const std::string set = dir_ + "/set";
  const std::map<std::string, std::string> configs{
      {"fused", "numangle: 16\nnumrho: 20\ninput_size: [64, 64]\nsources: [{dataset: 'synth:" + set +
                    "'}]\nvalidation: {lines: ['synth:" + set + ":val']}\noptimizer: {warmup: 1}\n"},
      {"lines", "backbone: mobilenetv2\nnumangle: 16\nnumrho: 20\ninput_size: [64, 64]\ninput: overlay\n"
                "train: ['synth:" + set + ":train']\n"}};
  for (const auto& [kind, body] : configs) {
    for (const char* run : {"single", "group"}) {
      const std::string out = dir_ + "/" + kind + "-" + run;
      std::ofstream(out + ".yaml") << body << "iterations: 1\nbatch_size: 4\noutput_dir: " << out << "\n";
    }
    const std::string single = dir_ + "/" + kind + "-single", group = dir_ + "/" + kind + "-group";
    const Outcome one = Agronav("train " + kind + " --threads 1 --synchronized-batch-norm --config " + single + ".yaml");
    ASSERT_EQ(one.exit_code, 0) << one.output;
    for (const Outcome& o : TrainAsGroup(kind + " --config " + group + ".yaml", 2)) ASSERT_EQ(o.exit_code, 0) << o.output;
    const std::vector<TrainingLogRow> one_log = ReadTrainingLog(single + "/train_log.csv");
    const std::vector<TrainingLogRow> group_log = ReadTrainingLog(group + "/train_log.csv");
    ASSERT_EQ(one_log.size(), 1u) << kind;
    ASSERT_EQ(group_log.size(), 1u) << kind;
    EXPECT_EQ(one_log[0].iteration, 1) << kind;
    EXPECT_EQ(group_log[0].iteration, 1) << kind;
    EXPECT_GT(one_log[0].loss, 0) << kind;
    EXPECT_NEAR(group_log[0].loss, one_log[0].loss, 1e-5 * one_log[0].loss) << kind;
  }
}

// A rank that fails makes the others stop with a message naming the group,
// long before the group's timeout; a rank that never comes, after it.
TEST_F(TrainAsTwoProcesses, ARankThatStopsStopsTheOthers) {
  const std::string config = SegConfig(dir_ + "/set", dir_ + "/failing", 2, 4);
  const auto started = std::chrono::steady_clock::now();
  const std::string port = std::to_string(FreePort());
  auto rank1 = std::async(std::launch::async, [&] {
    // Its data set is gone: it fails after joining, while opening it.
    return Agronav("train seg --threads 1 --group-timeout 60 --config " +
                       SegConfig(dir_ + "/nothing-here", dir_ + "/failing-1", 2, 4),
                   "WORLD_SIZE=2 RANK=1 MASTER_PORT=" + port);
  });
  const Outcome rank0 = Agronav("train seg --threads 1 --group-timeout 60 --config " + config,
                                "WORLD_SIZE=2 RANK=0 MASTER_PORT=" + port);
  const Outcome failed = rank1.get();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  EXPECT_EQ(failed.exit_code, 1) << failed.output;
  EXPECT_THAT(failed.output, HasSubstr("nothing-here"));
  EXPECT_EQ(rank0.exit_code, 1) << rank0.output;
  EXPECT_THAT(rank0.output, HasSubstr("data-parallel training: rank 0 of 2"));
  EXPECT_THAT(rank0.output, HasSubstr("another rank stopped"));
  EXPECT_LT(seconds, 50);

  const Outcome alone = Agronav("train seg --threads 1 --group-timeout 2 --config " + config,
                                "WORLD_SIZE=2 RANK=0 MASTER_PORT=" + std::to_string(FreePort()));
  EXPECT_EQ(alone.exit_code, 1);
  EXPECT_THAT(alone.output, HasSubstr("could not join the group"));
  EXPECT_THAT(alone.output, HasSubstr("within 2 s"));
  // And a batch that does not split into equal shards is refused by every rank.
  for (const Outcome& o : TrainAsGroup("seg --config " + SegConfig(dir_ + "/set", dir_ + "/odd", 2, 3), 2)) {
    EXPECT_EQ(o.exit_code, 1);
    EXPECT_THAT(o.output, HasSubstr("batch_size 3: must divide by the world size 2"));
  }
}

}  // namespace
}  // namespace agronav
