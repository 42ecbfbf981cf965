// The report's figures, as PNG files in the output folder (chart.h draws them):
//   loss_per_round.png   average validation loss per round (epoch) of each mode
//   clusters_pca.png     Fig. 7: the mean embeddings in their first two principal axes,
//                        coloured by Fed-EC cluster, noise as crosses, joiners as squares
//   epochs_sweep.png     Fig. 3: Fed-EC's loss per round for each E, the target dashed
//   codec_bytes.png      bytes each robot uploads per round with each codec
//   codec_loss.png       Fed-EC's loss per round with each codec
//
// Thread-safety: pure functions of the result.
#ifndef FEDEC_TOOLS_EXPERIMENT_FIGURES_H_
#define FEDEC_TOOLS_EXPERIMENT_FIGURES_H_

#include <string>
#include <vector>

#include "common/base/status.h"
#include "tools/experiment/experiment.h"

namespace fedec::experiment {

// Writes every figure the result has data for; returns the file names written.
StatusOr<std::vector<std::string>> WriteFigures(const ExperimentResult& result,
                                                const std::string& out_dir);

}  // namespace fedec::experiment

#endif  // FEDEC_TOOLS_EXPERIMENT_FIGURES_H_
