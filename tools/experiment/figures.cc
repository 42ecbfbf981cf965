#include "tools/experiment/figures.h"

#include <algorithm>

#include "fmt/format.h"
#include "tools/experiment/chart.h"

namespace fedec::experiment {
namespace {

std::vector<double> OneTo(size_t n) {
  std::vector<double> x;
  for (size_t i = 1; i <= n; ++i) x.push_back(static_cast<double>(i));
  return x;
}

Series RoundSeries(const std::string& name, const std::vector<double>& y, int color) {
  return Series{name, OneTo(y.size()), y, PaletteColor(color), true};
}

Status LossPerRound(const ExperimentResult& r, const std::string& path) {
  LineChart c;
  c.title =
      fmt::format("{}: average validation loss per round (Local/Central: per epoch)", r.preset);
  c.x_label = "round";
  c.y_label = "avg validation loss";
  int color = 0;
  for (const ModeOutcome* m : {&r.local, &r.central, &r.fedavg, &r.fedec}) {
    c.series.push_back(RoundSeries(m->name, m->AverageByRound(), color++));
  }
  for (const ModeOutcome& m : r.extra) {
    c.series.push_back(RoundSeries(m.name, m.AverageByRound(), color++));
  }
  return WriteLineChart(path, c);
}

Status ClustersPca(const ExperimentResult& r, const std::string& path) {
  ScatterChart c;
  c.title = fmt::format("Fed-EC clusters of the mean embeddings (PCA; ARI {:.2f})", r.ari);
  c.x_label = fmt::format("PC1 ({:.0f} % of variance)", 100 * r.explained_variance[0]);
  c.y_label = fmt::format("PC2 ({:.0f} %)", 100 * r.explained_variance[1]);
  std::vector<int> seen;
  for (size_t i = 0; i < r.robots.size(); ++i) {
    const int cluster = r.fedec.clusters[i];
    const bool noise = cluster < 0;
    c.points.push_back({r.robot_projection[i][0], r.robot_projection[i][1],
                        noise ? Rgb{0, 0, 0} : PaletteColor(cluster),
                        noise ? Marker::kCross : Marker::kDisc,
                        fmt::format("{} {}", r.robots[i].id, r.robots[i].environment)});
    if (!noise && std::find(seen.begin(), seen.end(), cluster) == seen.end()) {
      seen.push_back(cluster);
    }
  }
  std::sort(seen.begin(), seen.end());
  for (int k : seen) c.legend.push_back({fmt::format("cluster {}", k), PaletteColor(k)});
  c.legend.push_back({"noise", Rgb{0, 0, 0}, Marker::kCross});
  for (size_t j = 0; j < r.joiners.size() && j < r.joiner_projection.size(); ++j) {
    const int cluster = r.transfer.size() > j ? r.transfer[j].cluster : -1;
    c.points.push_back({r.joiner_projection[j][0], r.joiner_projection[j][1],
                        cluster < 0 ? Rgb{0, 0, 0} : PaletteColor(cluster), Marker::kSquare,
                        fmt::format("{} {} (joins)", r.joiners[j].id, r.joiners[j].environment)});
  }
  if (!r.joiners.empty()) c.legend.push_back({"joining robot", Rgb{0, 0, 0}, Marker::kSquare});
  return WriteScatterChart(path, c);
}

Status EpochsSweep(const ExperimentResult& r, const std::string& path) {
  LineChart c;
  c.title = "Fed-EC: average validation loss per round for local epochs E";
  c.x_label = "round";
  c.y_label = "avg validation loss";
  int color = 0;
  for (const SweepPoint& p : r.sweep) {
    c.series.push_back(
        RoundSeries(fmt::format("E={} ({})", p.local_epochs,
                                p.rounds_to_target ? fmt::format("{} rounds", *p.rounds_to_target)
                                                   : std::string("not reached")),
                    p.average_by_round, color++));
  }
  c.reference_y = r.target_loss;
  c.reference_label = "target";
  return WriteLineChart(path, c);
}

Status CodecBytes(const ExperimentResult& r, const std::string& path) {
  BarChart c;
  c.title = "Bytes a robot uploads per round (rounds 2.., deltas) by codec";
  c.y_label = "bytes per robot per round";
  for (const CodecOutcome& k : r.codecs) {
    c.categories.push_back(k.codec);
    c.values.push_back(static_cast<double>(k.bytes_per_robot_per_round));
    c.value_labels.push_back(fmt::format("{:.0f} kB", k.bytes_per_robot_per_round / 1e3));
  }
  return WriteBarChart(path, c);
}

Status CodecLoss(const ExperimentResult& r, const std::string& path) {
  LineChart c;
  c.title = "Fed-EC: average validation loss per round by update codec";
  c.x_label = "round";
  c.y_label = "avg validation loss";
  int color = 0;
  for (const CodecOutcome& k : r.codecs) {
    c.series.push_back(RoundSeries(k.codec, k.average_by_round, color++));
  }
  return WriteLineChart(path, c);
}

}  // namespace

StatusOr<std::vector<std::string>> WriteFigures(const ExperimentResult& result,
                                                const std::string& out_dir) {
  std::vector<std::string> written;
  auto write = [&](const std::string& name,
                   Status (*fn)(const ExperimentResult&, const std::string&)) -> Status {
    RETURN_IF_ERROR(fn(result, out_dir + "/" + name));
    written.push_back(name);
    return OkStatus();
  };
  RETURN_IF_ERROR(write("loss_per_round.png", LossPerRound));
  RETURN_IF_ERROR(write("clusters_pca.png", ClustersPca));
  if (!result.sweep.empty()) RETURN_IF_ERROR(write("epochs_sweep.png", EpochsSweep));
  if (!result.codecs.empty()) {
    RETURN_IF_ERROR(write("codec_bytes.png", CodecBytes));
    RETURN_IF_ERROR(write("codec_loss.png", CodecLoss));
  }
  return written;
}

}  // namespace fedec::experiment
