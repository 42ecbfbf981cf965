// ReportMarkdown and WriteReport (report.h).
#include <algorithm>
#include <sstream>

#include "common/base/files.h"
#include "fmt/format.h"
#include "tools/experiment/figures.h"
#include "tools/experiment/report.h"

namespace fedec::experiment {
namespace {

std::string Loss(double v) { return fmt::format("{:.5f}", v); }
std::string Pct(double v) { return fmt::format("{:.0f}", 100 * v); }
std::string Cluster(int k) { return k < 0 ? std::string("noise") : std::to_string(k); }

void Setup(const ExperimentResult& r, std::ostringstream& md) {
  const ExperimentOptions& o = r.options;
  md << fmt::format("# fedec experiment: {} on {}\n\n", r.preset, o.data_dir);
  md << fmt::format(
      "{} robots train from the start, {} join later; model {} ({} parameters); {} rounds, "
      "E = {} local epochs per round; robots' codec {}; transport {}; initial-model seed {}; "
      "batch {}, Adam lr {}; data fraction {}; budget {}; fleet seed {}. Run time {:.0f} s.\n\n",
      r.robots.size(), r.joiners.size(), r.preset, r.parameters, o.rounds, o.local_epochs, o.codec,
      o.transport, o.seed, o.train.batch, o.train.learning_rate, o.data_fraction, o.budget,
      r.fleet_seed ? std::to_string(*r.fleet_seed) : std::string("unknown"), r.seconds);
  md << fmt::format(
      "**Epoch budget** (the paper's, Sec. V): Local and Central train {} epochs (one per "
      "round), FedAvg and Fed-EC {} x {} = {} local epochs on every robot. Every model starts "
      "from the same initial weights; each robot is scored on its own validation split "
      "(fedec-robot's split: {:.0f} % by path hash, seed {}).\n\n",
      r.local.epochs_total, o.local_epochs, o.rounds, r.fedec.epochs_total, 100 * kRobotValFraction,
      kRobotSplitSeed);
}

uint64_t PerRound(const std::vector<uint64_t>& bytes, size_t rounds) {
  uint64_t sum = 0;
  for (uint64_t b : bytes) sum += b;
  return bytes.empty() || rounds == 0 ? 0 : sum / (bytes.size() * rounds);
}

// Bytes up and down per robot per round of the FL modes (means over robots and rounds).
void FlBytes(const ExperimentResult& r, std::ostringstream& md) {
  md << "### Bytes per robot per round (FL modes)\n\n| mode | up | down |\n|---|---|---|\n";
  auto row = [&](const char* name, const ModeOutcome& m) {
    const size_t rounds = m.val_loss.size();
    md << fmt::format("| {} | {} | {} |\n", name, PerRound(m.upload_bytes, rounds),
                      PerRound(m.download_bytes, rounds));
  };
  row("FedAvg", r.fedavg);
  row("Fed-EC", r.fedec);
  for (const ModeOutcome& m : r.extra) row(m.name == "ifca" ? "IFCA" : "CFL", m);
  md << "\nDown: the cluster model blobs each robot is sent (fp32 + zlib, as fedec-server "
        "sends them; IFCA sends all k; a noise robot gets none; 0 over --transport tcp, "
        "which counts uploads only).\n\n";
}

void EpsRules(const ExperimentResult& r, std::ostringstream& md) {
  if (r.eps_rules.empty()) return;
  md << "### DBSCAN eps rules on these embeddings\n\n"
     << "| rule | eps | clusters | noise robots | ARI |\n|---|---|---|---|---|\n";
  for (const EpsRuleOutcome& e : r.eps_rules) {
    md << fmt::format("| {} | {:.4f} | {} | {} | {:.3f} |\n", e.rule, e.eps, e.clusters,
                      e.noise_robots, e.ari);
  }
  md << fmt::format("\nThis run's Fed-EC used --eps {}.\n\n", r.options.eps);
}

void TableOne(const ExperimentResult& r, std::ostringstream& md) {
  md << "## Table I: average validation loss\n\n"
     << "| mode | avg val loss | IPR (%) | local epochs | run time (s) |\n|---|---|---|---|---|\n";
  auto row = [&](const char* name, const ModeOutcome& m, const double* ipr) {
    md << fmt::format("| {} | {} | {} | {} | {:.0f} |\n", name, Loss(m.AverageFinalLoss()),
                      ipr ? Pct(*ipr) : "-", ipr ? m.epochs_per_round : m.epochs_total, m.seconds);
  };
  row("Local", r.local, nullptr);
  row("Central", r.central, nullptr);
  row("FedAvg", r.fedavg, &r.fedavg_ipr);
  row("Fed-EC", r.fedec, &r.fedec_ipr);
  for (size_t k = 0; k < r.extra.size(); ++k) {
    row(r.extra[k].name == "ifca" ? "IFCA" : "CFL", r.extra[k], &r.extra_ipr[k]);
  }
  md << fmt::format("| (untrained initial model) | {} | - | 0 | - |\n", Loss(r.untrained_loss));
  md << "\nIPR: the share of robots whose FL model has a lower validation loss than their "
        "local model.\n\n### Per robot\n\n"
     << "| robot | env | train / val | Local | Central | FedAvg | Fed-EC | Fed-EC cluster |\n"
     << "|---|---|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < r.robots.size(); ++i) {
    md << fmt::format("| {} | {} | {} / {} | {} | {} | {} | {} | {} |\n", r.robots[i].id,
                      r.robots[i].environment, r.robots[i].train_samples,
                      r.robots[i].validation_samples, Loss(r.local.final_loss()[i]),
                      Loss(r.central.final_loss()[i]), Loss(r.fedavg.final_loss()[i]),
                      Loss(r.fedec.final_loss()[i]), Cluster(r.fedec.clusters[i]));
  }
  md << "\n![loss per round](loss_per_round.png)\n\n";
  FlBytes(r, md);
}

void Shape(const ExperimentResult& r, std::ostringstream& md) {
  const double local = r.local.AverageFinalLoss(), central = r.central.AverageFinalLoss();
  const double fedavg = r.fedavg.AverageFinalLoss(), fedec = r.fedec.AverageFinalLoss();
  auto yes = [](bool b) { return b ? "yes" : "**no**"; };
  md << "### The paper's shape, checked on this run\n\n"
     << fmt::format("- Central <= Fed-EC: {} ({} vs {})\n", yes(central <= fedec), Loss(central),
                    Loss(fedec))
     << fmt::format("- Fed-EC < Local: {} ({} vs {})\n", yes(fedec < local), Loss(fedec),
                    Loss(local))
     << fmt::format("- Fed-EC < FedAvg: {} ({} vs {})\n", yes(fedec < fedavg), Loss(fedec),
                    Loss(fedavg))
     << fmt::format("- IPR Fed-EC > FedAvg: {} ({} % vs {} %)\n\n", yes(r.fedec_ipr > r.fedavg_ipr),
                    Pct(r.fedec_ipr), Pct(r.fedavg_ipr));
}

void Clustering(const ExperimentResult& r, std::ostringstream& md) {
  md << fmt::format(
            "## Clusters against environments\n\nAdjusted Rand index of Fed-EC's "
            "last-round clusters against the environments: **{:.3f}** (1 = the same "
            "partition; noise counts as one more label).\n\n",
            r.ari)
     << "| robot | environment | Fed-EC cluster |\n|---|---|---|\n";
  for (size_t i = 0; i < r.robots.size(); ++i) {
    md << fmt::format("| {} | {} | {} |\n", r.robots[i].id, r.robots[i].environment,
                      Cluster(r.fedec.clusters[i]));
  }
  for (const TransferOutcome& t : r.transfer) {
    md << fmt::format("| {} (joins) | {} | {} |\n", t.id, t.environment, Cluster(t.cluster));
  }
  md << "\n![clusters](clusters_pca.png)\n\n";
  EpsRules(r, md);
}

void Transfer(const ExperimentResult& r, std::ostringstream& md) {
  if (r.transfer.empty()) return;
  md << "## Transfer to the joining robots\n\nValidation loss on the joining robot's own "
        "validation split of: the model Fed-EC hands it on JOIN (no training), the FedAvg "
        "global model, a model trained only on its own data ("
     << r.options.rounds << " epochs), and the untrained initial model.\n\n"
     << "| robot | env | cluster | Fed-EC cluster model | FedAvg model | own data only | "
        "initial |\n|---|---|---|---|---|---|---|\n";
  for (const TransferOutcome& t : r.transfer) {
    md << fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", t.id, t.environment,
                      Cluster(t.cluster), Loss(t.cluster_model_loss), Loss(t.fedavg_model_loss),
                      Loss(t.local_only_loss), Loss(t.initial_model_loss));
  }
  md << "\nWhy JOIN placed them (server::DecideJoin, fed_ec_round.h): a joiner goes to the "
        "cluster of its nearest core point within eps; else, with two clusters or more, to "
        "the cluster of its nearest robot when that robot is clustered and within the join "
        "radius, half that cluster's separation from the other clusters.\n\n"
     << "| robot | nearest robot | nearest core point | eps | join radius | placed by |\n"
        "|---|---|---|---|---|---|\n";
  for (const TransferOutcome& t : r.transfer) {
    md << fmt::format("| {} | {:.4f} | {:.4f} | {:.4f} | {} | {} |\n", t.id, t.nearest_distance,
                      t.nearest_core_distance, t.eps,
                      t.join_radius > 0 ? fmt::format("{:.4f}", t.join_radius) : "-",
                      t.within_eps ? "eps" : (t.cluster >= 0 ? "join radius" : "- (noise)"));
  }
  md << "\n";
}

void Sweep(const ExperimentResult& r, std::ostringstream& md) {
  if (r.sweep.empty()) return;
  md << fmt::format(
      "## Local epochs E against rounds to a target (Fig. 3)\n\nTarget loss "
      "{} = {}. Fed-EC runs with each E (same rounds, codec, seeds); a sweep run "
      "stops at the first round that reaches the target (the run with the main E "
      "is the main Fed-EC run).\n\n| E | rounds to target | last avg val loss | "
      "run time (s) |\n|---|---|---|---|\n",
      Loss(r.target_loss), r.target_rule);
  for (const SweepPoint& p : r.sweep) {
    md << fmt::format("| {} | {} | {} | {:.0f} |\n", p.local_epochs,
                      p.rounds_to_target ? std::to_string(*p.rounds_to_target)
                                         : fmt::format("not in {}", p.average_by_round.size()),
                      Loss(p.average_by_round.back()), p.seconds);
  }
  md << "\n![epochs sweep](epochs_sweep.png)\n\n";
}

void Bytes(const ExperimentResult& r, std::ostringstream& md) {
  md << "## Bytes uploaded\n\nPer robot over the whole run: Local uploads nothing, Central "
        "its raw dataset files (what central learning must move), FedAvg and Fed-EC their "
        "encoded updates (codec "
     << r.options.codec << ").\n\n"
     << "| robot | Local | Central (raw data) | FedAvg | Fed-EC |\n|---|---|---|---|---|\n";
  for (size_t i = 0; i < r.robots.size(); ++i) {
    md << fmt::format("| {} | 0 | {} | {} | {} |\n", r.robots[i].id, r.central.upload_bytes[i],
                      r.fedavg.upload_bytes[i], r.fedec.upload_bytes[i]);
  }
  if (r.codecs.empty()) return;
  const auto noise = std::count(r.fedec.clusters.begin(), r.fedec.clusters.end(), -1);
  md << "\n### Fed-EC with each update codec\n\nRound 1 sends whole models (no base yet); "
        "later rounds send deltas against the last cluster model. A noise robot receives no "
        "cluster model, so it has no base and sends its whole model every round (fp16 for "
        "topk): "
     << noise << " of " << r.robots.size()
     << " robots were noise in the main run, and the per-round means include them.\n\n"
     << "| codec | bytes per robot, round 1 | bytes per robot per later round | final avg "
        "val loss |\n|---|---|---|---|\n";
  for (const CodecOutcome& c : r.codecs) {
    md << fmt::format("| {} | {} | {} | {} |\n", c.codec, c.first_round_bytes_per_robot,
                      c.bytes_per_robot_per_round, Loss(c.final_average_loss));
  }
  md << "\n![codec bytes](codec_bytes.png)\n![codec loss](codec_loss.png)\n\n";
}

void Models(const ExperimentResult& r, std::ostringstream& md) {
  md << "## Saved models\n\nEvery trained model is a fp32 weight blob (proto_bin "
        "blob_format.h, written by proto::WriteBlobFile; `fedec blob info FILE` reads it):\n\n"
        "- `models/local/<robot>.blob`: each robot's local model (joining robots: trained on "
        "their own data only)\n- `models/central/central.blob`: the one central model\n"
        "- `models/fedavg/<robot>.blob`: the FedAvg model each robot holds (joining robots: "
        "the global model they are handed)\n- `models/fedec/<robot>.blob`: the Fed-EC model "
        "each robot holds (its cluster model, or its own model when noise; joining robots: "
        "the cluster model handed on JOIN, no file when they are noise)\n\n"
     << r.model_files.size() << " files written.\n";
}

}  // namespace

std::string ReportMarkdown(const ExperimentResult& r, const std::vector<std::string>&) {
  std::ostringstream md;
  Setup(r, md);
  TableOne(r, md);
  Shape(r, md);
  Clustering(r, md);
  Transfer(r, md);
  Sweep(r, md);
  Bytes(r, md);
  Models(r, md);
  return md.str();
}

Status WriteReport(const ExperimentResult& result, const std::string& json_path) {
  const std::string& out = result.options.out_dir;
  RETURN_IF_ERROR(base::MakeDirectories(out));
  ASSIGN_OR_RETURN(std::vector<std::string> figures, WriteFigures(result, out));
  RETURN_IF_ERROR(base::WriteFileAtomically(out + "/report.md", ReportMarkdown(result, figures)));
  const std::string json = ResultToJson(result).dump(2) + "\n";
  RETURN_IF_ERROR(base::WriteFileAtomically(out + "/experiment.json", json));
  if (!json_path.empty()) RETURN_IF_ERROR(base::WriteFileAtomically(json_path, json));
  return OkStatus();
}

}  // namespace fedec::experiment
