// Trainer: the on-board training loop. Epochs over a data::SampleSource with a batch
// size, a seeded shuffle, the augmentations of MODELS.md (batch_builder.h), Adam with
// weight decay, and a validation loss per epoch on a held-out split. Before the first
// epoch Train sets the model's dataset-level loss weights from its training split
// (ComputeLossWeights: WayFAST's w_bin, once over the split as the reference does).
//
// Samples are resized to the preset's input size when theirs differs (BatchBuilder).
// The split is random and seeded: `validation_fraction` of the indices (rounded down;
// at least one when the fraction is positive and there are two samples or more) are
// held out, as the reference's random 80/20 split. The last partial batch of an epoch
// is trained on.
//
// A non-finite loss or gradient stops training before the optimizer step with a
// kFailedPrecondition error naming the epoch, the step and the value, so a NaN never
// reaches the weights; the model keeps its last finite weights.
//
// Thread-safety: not thread-safe. The model and the source must outlive the trainer;
// the source's Get() is called from the training thread only.
#ifndef FEDEC_COMMON_MODELS_TRAINER_H_
#define FEDEC_COMMON_MODELS_TRAINER_H_

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "common/data/sample.h"
#include "common/models/batch_builder.h"
#include "common/models/model.h"
#include "common/models/presets.h"
#include "common/nn/losses.h"

namespace fedec::models {

struct TrainOptions {
  int epochs = 1;
  int batch_size = 16;
  float learning_rate = 1e-4f;  // The reference's Adam lr and weight decay.
  float weight_decay = 1e-5f;
  double validation_fraction = 0.2;
  uint64_t seed = 0;  // Split, shuffle and augmentation.
  bool augment = true;
  AugmentOptions augment_options;
  // Called with one line of progress per epoch (and every `progress_every_steps` steps
  // when positive); null for silence.
  std::function<void(const std::string&)> progress;
  int progress_every_steps = 0;
};

struct EpochReport {
  int epoch = 0;                    // 1-based.
  double train_loss = 0.0;          // Mean over the epoch's samples.
  std::optional<double> val_loss;   // Absent without a validation split.
  int64_t steps = 0;
  double seconds = 0.0;
};

struct TrainReport {
  std::vector<EpochReport> epochs;
  int64_t train_samples = 0;
  int64_t val_samples = 0;
};

class Trainer {
 public:
  // REQUIRES: model is an instance of `preset`.
  Trainer(Model* model, PresetInfo preset, TrainOptions options);

  // Trains for options.epochs over `source`. Errors: a sample the source cannot read or
  // the batch builder rejects, a non-finite loss or gradient, an empty source.
  StatusOr<TrainReport> Train(const data::SampleSource& source);

  // The mean loss over the given indices of `source` in evaluation mode (running
  // batch-norm statistics), without augmentation.
  StatusOr<double> Evaluate(const data::SampleSource& source, const std::vector<size_t>& indices);

 private:
  Status Fetch(const data::SampleSource& source, const std::vector<size_t>& indices,
               size_t begin, size_t end, nn::Rng* rng, Batch* batch);
  Status Step(int epoch, int64_t step, const Batch& batch, double* loss);

  Model* model_;
  PresetInfo preset_;
  TrainOptions options_;
  BatchBuilder builder_;
  std::vector<data::Sample> samples_;  // Reused per batch.
  Tensor grad_;
};

// The histogram of mu over the path pixels of `indices` of `source` (WayFAST presets), at
// the preset's size as the trainer builds batches, without augmentation (a flip does not
// change it). Errors as Train's for a bad sample; INVALID_ARGUMENT for a BADGR preset.
StatusOr<std::array<double, nn::kWayfastBins>> WayfastPathBinCounts(
    const PresetInfo& preset, const data::SampleSource& source, const std::vector<size_t>& indices);

// The dataset-level loss weights of `preset` over `indices` of `source` (Model::
// LossWeights): WayFAST's w_bin from WayfastPathBinCounts; empty for BADGR.
StatusOr<std::vector<float>> ComputeLossWeights(const PresetInfo& preset,
                                                const data::SampleSource& source,
                                                const std::vector<size_t>& indices);

// Splits [0, n) at random into (train, validation) indices; see the header comment.
void SplitIndices(size_t n, double validation_fraction, uint64_t seed,
                  std::vector<size_t>* train, std::vector<size_t>* validation);

}  // namespace fedec::models

#endif  // FEDEC_COMMON_MODELS_TRAINER_H_
