#include "tools/experiment/robot_training.h"

namespace fedec::experiment {

StatusOr<models::TrainReport> TrainEpochs(models::Model* model, const models::PresetInfo& preset,
                                          const data::SampleSource& source, int epochs,
                                          uint64_t seed, const TrainSettings& settings) {
  models::TrainOptions options;
  options.epochs = epochs;
  options.batch_size = settings.batch;
  options.learning_rate = static_cast<float>(settings.learning_rate);
  options.validation_fraction = 0;
  options.seed = seed;
  models::Trainer trainer(model, preset, options);
  return trainer.Train(source);
}

StatusOr<double> ValidationLoss(models::Model* model, const models::PresetInfo& preset,
                                const RobotData& robot) {
  RETURN_IF_ERROR(model->SetLossWeights(robot.score_loss_weights));
  models::Trainer trainer(model, preset, models::TrainOptions{});
  return trainer.Evaluate(*robot.dataset, robot.validation_rows);
}

}  // namespace fedec::experiment
