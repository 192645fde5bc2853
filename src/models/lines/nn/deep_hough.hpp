// Internal: the Deep Hough Transform operator (algorithms.md, sections 1.1-1.4)
// as a libtorch autograd function on the CPU.
//
// Voting is linear, Y = A X, with the same 0/1 matrix A for every channel and
// batch item: each pixel votes once per angle into its nearest rho bin. A is
// kept as one rho table per (feature size, numangle, numrho); forward
// scatters channel vectors (NHWC) into their bins, backward gathers them
// (the exact transpose). Both split the work across threads without locks.
#pragma once

#include <cstdint>
#include <vector>

#include <torch/torch.h>

namespace agronav::nn {

// The rho bin of every pixel at every angle, built with the reference's
// float32 arithmetic: angles accumulated in float, cos / sin divided by the
// float irho, round half away from zero.
struct HoughVotingTable {
  int height = 0, width = 0, numangle = 0, numrho = 0;
  std::vector<std::uint16_t> rho;           // [numangle][height][width], for the forward scatter
  std::vector<std::uint16_t> rho_by_pixel;  // [height * width][numangle], for the backward gather

  HoughVotingTable(int height, int width, int numangle, int numrho);
  int RhoBin(int angle, int y, int x) const { return rho[(static_cast<size_t>(angle) * height + y) * width + x]; }
};

// One shared table per shape (built once, thread-safe).
const HoughVotingTable& VotingTableFor(int height, int width, int numangle, int numrho);

// Forward voting without autograd: [N, C, H, W] -> [N, C, numangle, numrho]
// (the result is channels-last in memory).
torch::Tensor HoughVote(const torch::Tensor& features, const HoughVotingTable& table);
// The transpose: [N, C, numangle, numrho] -> [N, C, H, W] (channels-last).
torch::Tensor HoughVoteTranspose(const torch::Tensor& votes, const HoughVotingTable& table);

// The same votes in libtorch's own operations (an index_add over the table's
// bins, in the same order): what a traced export records, since tracing sees
// no raw loops. The operator takes it while tracing.
torch::Tensor HoughVoteByIndexAdd(const torch::Tensor& features, const HoughVotingTable& table);

// The differentiable operator: float32 input [N, C, H, W].
torch::Tensor DeepHoughTransform(const torch::Tensor& features, int numangle, int numrho);

}  // namespace agronav::nn
