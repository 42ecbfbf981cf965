#include "tools/experiment/baseline_runs.h"

#include <chrono>
#include <memory>

#include "common/base/stats.h"
#include "fmt/format.h"
#include "tools/experiment/union_source.h"

namespace fedec::experiment {
namespace {

}  // namespace

StatusOr<BaselineResult> RunLocal(const std::vector<const RobotData*>& robots,
                                  const models::PresetInfo& preset,
                                  const BaselineOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  BaselineResult result;
  result.val_loss.assign(options.epochs, std::vector<double>(robots.size(), 0));
  for (size_t i = 0; i < robots.size(); ++i) {
    const RobotData& r = *robots[i];
    ASSIGN_OR_RETURN(std::unique_ptr<models::Model> model,
                     models::MakeModel(preset.name, options.init_seed));
    for (int e = 0; e < options.epochs; ++e) {
      RETURN_IF_ERROR(
          TrainEpochs(model.get(), preset, *r.train, 1, RobotRoundSeed(e), options.train)
              .status()
              .WithContext(fmt::format("local training of {}", r.member.id)));
      ASSIGN_OR_RETURN(result.val_loss[e][i], ValidationLoss(model.get(), preset, r));
    }
    result.models.push_back(model->ToModelState());
    result.train_samples += static_cast<int64_t>(r.train_rows.size());
    if (options.progress) {
      options.progress(fmt::format("{}: {} epochs on {} samples, validation loss {:.5f}",
                                   r.member.id, options.epochs, r.train_rows.size(),
                                   result.val_loss.back()[i]));
    }
  }
  result.seconds = base::SecondsSince(start);
  return result;
}

StatusOr<BaselineResult> RunCentral(const std::vector<const RobotData*>& robots,
                                    const models::PresetInfo& preset,
                                    const BaselineOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<const data::SampleSource*> parts;
  for (const RobotData* r : robots) parts.push_back(r->train.get());
  UnionSource all(parts);
  BaselineResult result;
  result.train_samples = static_cast<int64_t>(all.size());
  ASSIGN_OR_RETURN(std::unique_ptr<models::Model> model,
                   models::MakeModel(preset.name, options.init_seed));
  for (int e = 0; e < options.epochs; ++e) {
    RETURN_IF_ERROR(TrainEpochs(model.get(), preset, all, 1, RobotRoundSeed(e), options.train)
                        .status()
                        .WithContext("central training"));
    std::vector<double> losses;
    double sum = 0;
    for (const RobotData* r : robots) {
      ASSIGN_OR_RETURN(double loss, ValidationLoss(model.get(), preset, *r));
      losses.push_back(loss);
      sum += loss;
    }
    result.val_loss.push_back(std::move(losses));
    if (options.progress) {
      options.progress(fmt::format("epoch {}/{} on {} samples: average validation loss {:.5f}",
                                   e + 1, options.epochs, all.size(),
                                   sum / static_cast<double>(robots.size())));
    }
  }
  result.models.push_back(model->ToModelState());
  result.seconds = base::SecondsSince(start);
  return result;
}

}  // namespace fedec::experiment
