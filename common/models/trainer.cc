#include "common/models/trainer.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "common/nn/optimizer.h"

namespace fedec::models {
namespace {

void Shuffle(std::vector<size_t>* v, nn::Rng* rng) {
  for (size_t i = v->size(); i > 1; --i) std::swap((*v)[i - 1], (*v)[rng->Below(i)]);
}

std::string Format(const char* fmt, auto... args) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), fmt, args...);
  return buf;
}

}  // namespace

void SplitIndices(size_t n, double validation_fraction, uint64_t seed,
                  std::vector<size_t>* train, std::vector<size_t>* validation) {
  std::vector<size_t> all(n);
  std::iota(all.begin(), all.end(), 0);
  nn::Rng rng(seed ^ 0x5eed5eedULL);
  Shuffle(&all, &rng);
  size_t n_val = static_cast<size_t>(validation_fraction * static_cast<double>(n));
  if (validation_fraction > 0 && n_val == 0 && n >= 2) n_val = 1;
  validation->assign(all.begin(), all.begin() + static_cast<long>(n_val));
  train->assign(all.begin() + static_cast<long>(n_val), all.end());
}

Trainer::Trainer(Model* model, PresetInfo preset, TrainOptions options)
    : model_(model),
      preset_(preset),
      options_(std::move(options)),
      builder_(preset, options_.augment_options) {
  CHECK(model_ != nullptr);
  CHECK_EQ(model_->preset(), preset_.name);
  CHECK_GT(options_.batch_size, 0);
}

Status Trainer::Fetch(const data::SampleSource& source, const std::vector<size_t>& indices,
                      size_t begin, size_t end, nn::Rng* rng, Batch* batch) {
  samples_.clear();
  for (size_t i = begin; i < end; ++i) {
    StatusOr<data::Sample> s = source.Get(indices[i]);
    if (!s.ok()) return s.status().WithContext("reading sample " + std::to_string(indices[i]));
    samples_.push_back(std::move(*s));
  }
  Status built = builder_.Build(samples_, rng, batch);
  if (!built.ok()) return built.WithContext("samples " + std::to_string(indices[begin]) + "..");
  return OkStatus();
}

Status Trainer::Step(int epoch, int64_t step, const Batch& batch, double* loss) {
  model_->ZeroGrad();
  const Tensor& out = model_->Forward(batch);
  const float l = model_->Loss(batch, out, &grad_);
  if (!std::isfinite(l)) {
    return Status(StatusCode::kFailedPrecondition,
                  Format("training %s: epoch %d step %lld: loss is %f; stopped before the "
                         "update (check the learning rate and the input data)",
                         preset_.name.c_str(), epoch, static_cast<long long>(step), l));
  }
  model_->Backward(grad_);
  for (const Parameter* p : model_->parameters()) {
    for (int64_t i = 0; i < p->grad.size(); ++i) {
      if (!std::isfinite(p->grad[i])) {
        return Status(StatusCode::kFailedPrecondition,
                      Format("training %s: epoch %d step %lld: gradient of %s[%lld] is %f; "
                             "stopped before the update",
                             preset_.name.c_str(), epoch, static_cast<long long>(step),
                             p->name.c_str(), static_cast<long long>(i), p->grad[i]));
      }
    }
  }
  *loss = l;
  return OkStatus();
}

StatusOr<TrainReport> Trainer::Train(const data::SampleSource& source) {
  if (source.size() == 0) {
    return Status(StatusCode::kInvalidArgument, "training " + preset_.name + ": no samples");
  }
  std::vector<size_t> train, val;
  SplitIndices(source.size(), options_.validation_fraction, options_.seed, &train, &val);
  StatusOr<std::vector<float>> weights = ComputeLossWeights(preset_, source, train);
  if (!weights.ok()) return weights.status().WithContext("training " + preset_.name);
  if (Status s = model_->SetLossWeights(*weights); !s.ok()) return s;
  TrainReport report;
  report.train_samples = static_cast<int64_t>(train.size());
  report.val_samples = static_cast<int64_t>(val.size());
  nn::Adam adam(model_->parameters(),
                {.lr = options_.learning_rate, .weight_decay = options_.weight_decay});
  nn::Rng rng(options_.seed);
  Batch batch;
  const size_t bs = static_cast<size_t>(options_.batch_size);
  for (int epoch = 1; epoch <= options_.epochs; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    Shuffle(&train, &rng);
    model_->SetTraining(true);
    EpochReport e;
    e.epoch = epoch;
    double loss_sum = 0.0;
    for (size_t begin = 0; begin < train.size(); begin += bs) {
      const size_t end = std::min(train.size(), begin + bs);
      Status s = Fetch(source, train, begin, end, options_.augment ? &rng : nullptr, &batch);
      if (!s.ok()) return s.WithContext("training " + preset_.name);
      double loss = 0.0;
      s = Step(epoch, e.steps + 1, batch, &loss);
      if (!s.ok()) return s;
      adam.Step();
      ++e.steps;
      loss_sum += loss * static_cast<double>(end - begin);
      if (options_.progress && options_.progress_every_steps > 0 &&
          e.steps % options_.progress_every_steps == 0) {
        options_.progress(Format("epoch %d step %lld: loss %.5f", epoch,
                                 static_cast<long long>(e.steps), loss));
      }
    }
    e.train_loss = loss_sum / static_cast<double>(train.size());
    if (!val.empty()) {
      StatusOr<double> v = Evaluate(source, val);
      if (!v.ok()) return v.status();
      e.val_loss = *v;
    }
    e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (options_.progress) {
      options_.progress(Format("%s epoch %d/%d: train loss %.5f, val loss %s, %.1f s",
                               preset_.name.c_str(), epoch, options_.epochs, e.train_loss,
                               e.val_loss ? Format("%.5f", *e.val_loss).c_str() : "n/a",
                               e.seconds));
    }
    report.epochs.push_back(e);
  }
  model_->SetTraining(true);
  return report;
}

StatusOr<std::array<double, nn::kWayfastBins>> WayfastPathBinCounts(
    const PresetInfo& preset, const data::SampleSource& source, const std::vector<size_t>& indices) {
  if (preset.kind != ModelKind::kWayfast) {
    return Status(StatusCode::kInvalidArgument, preset.name + " has no mu bins");
  }
  const BatchBuilder builder(preset);
  std::array<double, nn::kWayfastBins> counts{};
  std::vector<data::Sample> samples;
  Batch batch;
  constexpr size_t kChunk = 16;
  for (size_t begin = 0; begin < indices.size(); begin += kChunk) {
    samples.clear();
    for (size_t i = begin; i < std::min(indices.size(), begin + kChunk); ++i) {
      StatusOr<data::Sample> s = source.Get(indices[i]);
      if (!s.ok()) return s.status().WithContext("reading sample " + std::to_string(indices[i]));
      samples.push_back(std::move(*s));
    }
    RETURN_IF_ERROR(builder.Build(samples, nullptr, &batch));
    nn::CountWayfastPathBins(batch.label, batch.mask, &counts);
  }
  return counts;
}

StatusOr<std::vector<float>> ComputeLossWeights(const PresetInfo& preset,
                                                const data::SampleSource& source,
                                                const std::vector<size_t>& indices) {
  if (preset.kind != ModelKind::kWayfast) return std::vector<float>{};
  ASSIGN_OR_RETURN(auto counts, WayfastPathBinCounts(preset, source, indices));
  const nn::WayfastBinWeights w = nn::WayfastBinWeightsFromCounts(counts);
  return std::vector<float>(w.begin(), w.end());
}

StatusOr<double> Trainer::Evaluate(const data::SampleSource& source,
                                   const std::vector<size_t>& indices) {
  if (indices.empty()) {
    return Status(StatusCode::kInvalidArgument, "evaluating " + preset_.name + ": no samples");
  }
  model_->SetTraining(false);
  Batch batch;
  double sum = 0.0;
  const size_t bs = static_cast<size_t>(options_.batch_size);
  for (size_t begin = 0; begin < indices.size(); begin += bs) {
    const size_t end = std::min(indices.size(), begin + bs);
    Status s = Fetch(source, indices, begin, end, nullptr, &batch);
    if (!s.ok()) {
      model_->SetTraining(true);
      return s.WithContext("evaluating " + preset_.name);
    }
    const float l = model_->Loss(batch, model_->Forward(batch), &grad_);
    if (!std::isfinite(l)) {
      model_->SetTraining(true);
      return Status(StatusCode::kFailedPrecondition,
                    Format("evaluating %s: loss is %f on samples from index %zu", preset_.name.c_str(),
                           l, indices[begin]));
    }
    sum += static_cast<double>(l) * static_cast<double>(end - begin);
  }
  model_->SetTraining(true);
  return sum / static_cast<double>(indices.size());
}

}  // namespace fedec::models
