// The server-side decisions of CFL (Sattler, Mueller and Samek, "Clustered Federated
// Learning: Model-Agnostic Distributed Multi-Task Optimization under Privacy
// Constraints", IEEE TNNLS 2020; reference code github.com/felisat/clustered-federated-
// learning, CFL notebook), as pure functions over the robots' updates dW = W_r - G_c:
//   - when a cluster splits: the reference splits cluster c when
//       ||mean dW|| < EPS_1  and  max ||dW_r|| > EPS_2  and |c| > 2 and round > 20,
//     with EPS_1 = 0.4, EPS_2 = 1.6 for its CNN. Absolute norms do not carry over to
//     another model, so fedec keeps their ratio: split when ||mean dW|| < split_ratio *
//     max ||dW_r|| (split_ratio = EPS_1 / EPS_2 = 0.25 by default): the cluster's mean
//     update has nearly vanished (a stationary point of the joint objective) while its
//     robots still pull hard in different directions;
//   - how: the bipartition of the reference, complete-linkage agglomerative clustering of
//     the pairwise cosine similarities of the updates down to two groups (sklearn's
//     AgglomerativeClustering(affinity="precomputed", linkage="complete") on -similarity).
// Only parameter tensors enter norms and similarities (batch-norm running statistics are
// not gradients).
//
// Thread-safety: pure functions.
#ifndef FEDEC_TOOLS_EXPERIMENT_CFL_PARTITION_H_
#define FEDEC_TOOLS_EXPERIMENT_CFL_PARTITION_H_

#include <array>
#include <vector>

#include "common/base/statusor.h"
#include "common/tensor/model_state.h"

namespace fedec::experiment {

// The parameter entries of `update`, flattened in tensor order.
std::vector<float> FlatParameters(const tensor::ModelState& update);

struct UpdateNorms {
  double mean_update_norm = 0;  // ||(1/n) sum dW_r||.
  double max_update_norm = 0;   // max_r ||dW_r||.
};
// REQUIRES: updates non-empty, equal lengths.
UpdateNorms ComputeUpdateNorms(const std::vector<std::vector<float>>& updates);

// Cosine similarity of every pair (1 on the diagonal; 0 against a zero update).
std::vector<std::vector<double>> CosineSimilarities(const std::vector<std::vector<float>>& updates);

// The two groups of complete-linkage clustering on distance -similarity, each ascending;
// ties merge the lowest indices first. INVALID_ARGUMENT for fewer than 2 points or a
// matrix that is not square.
StatusOr<std::array<std::vector<int>, 2>> Bipartition(
    const std::vector<std::vector<double>>& similarity);

// The split test above. `members` is the cluster's size.
bool ShouldSplit(const UpdateNorms& norms, int members, double split_ratio, int min_members);

}  // namespace fedec::experiment

#endif  // FEDEC_TOOLS_EXPERIMENT_CFL_PARTITION_H_
