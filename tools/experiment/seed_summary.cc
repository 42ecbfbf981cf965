#include "tools/experiment/seed_summary.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "common/base/files.h"
#include "fmt/format.h"
#include "fmt/ranges.h"
#include "tools/experiment/chart.h"

namespace fedec::experiment {
namespace {

using nlohmann::json;

// Table I's modes in the paper's order, then the clustered-FL methods.
const char* const kModes[] = {"local", "central", "fedavg", "fedec", "ifca", "cfl"};

std::string Label(const std::string& mode) {
  if (mode == "local") return "Local";
  if (mode == "central") return "Central";
  if (mode == "fedavg") return "FedAvg";
  if (mode == "fedec") return "Fed-EC";
  if (mode == "ifca") return "IFCA";
  return mode == "cfl" ? "CFL" : mode;
}

bool IsFl(const std::string& mode) { return mode != "local" && mode != "central"; }

ModeSummary SummarizeMode(const std::string& mode, const std::vector<json>& runs) {
  ModeSummary m;
  m.mode = mode;
  std::vector<double> ipr, up, down;
  std::vector<std::vector<double>> rounds;
  for (const json& r : runs) {
    if (!r["modes"].contains(mode)) continue;
    const json& j = r["modes"][mode];
    m.loss.push_back(j["avg_val_loss"].get<double>());
    if (j.contains("ipr")) ipr.push_back(j["ipr"].get<double>());
    up.push_back(j.value("upload_bytes_per_robot_per_round", 0.0));
    down.push_back(j.value("download_bytes_per_robot_per_round", 0.0));
    const std::vector<double> by_round = j["avg_val_loss_by_round"].get<std::vector<double>>();
    if (rounds.size() < by_round.size()) rounds.resize(by_round.size());
    for (size_t k = 0; k < by_round.size(); ++k) rounds[k].push_back(by_round[k]);
  }
  m.avg_val_loss = MeanAndStd(m.loss);
  m.ipr = MeanAndStd(ipr);
  for (const auto& values : rounds) m.by_round.push_back(MeanAndStd(values));
  m.upload_bytes_per_robot_per_round = MeanAndStd(up).mean;
  m.download_bytes_per_robot_per_round = MeanAndStd(down).mean;
  return m;
}

const ModeSummary* Find(const SeedSummary& s, const std::string& mode) {
  for (const ModeSummary& m : s.modes) {
    if (m.mode == mode) return &m;
  }
  return nullptr;
}

// "a < b" (strict) or "a <= b" over per-run values.
ClaimCheck Claim(std::string claim, const std::vector<double>& a, const std::vector<double>& b,
                 bool strict) {
  ClaimCheck c;
  c.claim = std::move(claim);
  const MeanStd ma = MeanAndStd(a), mb = MeanAndStd(b);
  auto less = [strict](double x, double y) { return strict ? x < y : x <= y; };
  c.on_mean = less(ma.mean, mb.mean);
  c.beyond_one_std = ma.mean + ma.std < mb.mean - mb.std;
  c.runs = static_cast<int>(std::min(a.size(), b.size()));
  for (int k = 0; k < c.runs; ++k) c.runs_holding += less(a[k], b[k]) ? 1 : 0;
  return c;
}

std::vector<double> Iprs(const std::vector<json>& runs, const std::string& mode) {
  std::vector<double> v;
  for (const json& r : runs) v.push_back(r["modes"][mode]["ipr"].get<double>());
  return v;
}

std::string Pm(const MeanStd& m) { return fmt::format("{:.4f} ± {:.4f}", m.mean, m.std); }

}  // namespace

MeanStd MeanAndStd(const std::vector<double>& values) {
  MeanStd m;
  m.n = static_cast<int>(values.size());
  if (values.empty()) return m;
  for (double v : values) m.mean += v;
  m.mean /= m.n;
  if (m.n < 2) return m;
  double sq = 0;
  for (double v : values) sq += (v - m.mean) * (v - m.mean);
  m.std = std::sqrt(sq / (m.n - 1));
  return m;
}

StatusOr<SeedSummary> SummarizeSeeds(const std::vector<json>& runs) {
  if (runs.empty()) return InvalidArgumentError("no experiment run to summarize");
  SeedSummary s;
  std::vector<double> untrained, ari;
  for (size_t k = 0; k < runs.size(); ++k) {
    const json& r = runs[k];
    for (const char* mode : {"local", "central", "fedavg", "fedec"}) {
      if (!r.contains("modes") || !r["modes"].contains(mode)) {
        return InvalidArgumentError(fmt::format("run {} has no mode '{}'", k + 1, mode));
      }
    }
    s.runs.push_back(fmt::format("fleet seed {}, init seed {}",
                                 r.value("fleet_seed", json(nullptr)).dump(),
                                 r.value("init_seed", r.value("seed", json(nullptr))).dump()));
    untrained.push_back(r.value("untrained_avg_val_loss", std::nan("")));
    ari.push_back(r["clustering"]["ari"].get<double>());
  }
  for (const char* mode : kModes) {
    ModeSummary m = SummarizeMode(mode, runs);
    if (!m.loss.empty()) s.modes.push_back(std::move(m));
  }
  s.untrained_loss = MeanAndStd(untrained);
  s.ari = MeanAndStd(ari);
  const auto& central = Find(s, "central")->loss;
  const auto& local = Find(s, "local")->loss;
  const auto& fedavg = Find(s, "fedavg")->loss;
  const auto& fedec = Find(s, "fedec")->loss;
  s.claims.push_back(Claim("Central <= Fed-EC", central, fedec, false));
  s.claims.push_back(Claim("Fed-EC < Local", fedec, local, true));
  s.claims.push_back(Claim("Fed-EC < FedAvg", fedec, fedavg, true));
  s.claims.push_back(Claim("IPR FedAvg < IPR Fed-EC", Iprs(runs, "fedavg"), Iprs(runs, "fedec"),
                           true));
  return s;
}

json SeedSummaryToJson(const SeedSummary& s) {
  json modes = json::object();
  for (const ModeSummary& m : s.modes) {
    json rounds_mean = json::array(), rounds_std = json::array();
    for (const MeanStd& r : m.by_round) rounds_mean.push_back(r.mean), rounds_std.push_back(r.std);
    json j = {{"avg_val_loss_mean", m.avg_val_loss.mean},
              {"avg_val_loss_std", m.avg_val_loss.std},
              {"avg_val_loss_per_run", m.loss},
              {"runs", m.avg_val_loss.n},
              {"avg_val_loss_by_round_mean", rounds_mean},
              {"avg_val_loss_by_round_std", rounds_std}};
    if (m.ipr.n > 0) {
      j["ipr_mean"] = m.ipr.mean;
      j["ipr_std"] = m.ipr.std;
      j["upload_bytes_per_robot_per_round"] = m.upload_bytes_per_robot_per_round;
      j["download_bytes_per_robot_per_round"] = m.download_bytes_per_robot_per_round;
    }
    modes[m.mode] = j;
  }
  json claims = json::array();
  for (const ClaimCheck& c : s.claims) {
    claims.push_back({{"claim", c.claim},
                      {"on_mean", c.on_mean},
                      {"beyond_one_std", c.beyond_one_std},
                      {"runs_holding", c.runs_holding},
                      {"runs", c.runs}});
  }
  return {{"runs", s.runs},
          {"modes", modes},
          {"untrained_avg_val_loss_mean", s.untrained_loss.mean},
          {"ari_mean", s.ari.mean},
          {"ari_std", s.ari.std},
          {"claims", claims}};
}

std::string SeedSummaryMarkdown(const SeedSummary& s, const std::vector<json>& runs) {
  std::ostringstream md;
  md << fmt::format("Table I over {} runs ({}): mean ± sample standard deviation.\n\n",
                    s.runs.size(), fmt::join(s.runs, "; "))
     << "| mode | avg val loss | IPR (%) | up B/robot/round | down B/robot/round |\n"
     << "|---|---|---|---|---|\n";
  for (const ModeSummary& m : s.modes) {
    const bool fl = IsFl(m.mode);
    md << fmt::format(
        "| {} | {} | {} | {} | {} |\n", Label(m.mode), Pm(m.avg_val_loss),
        fl ? fmt::format("{:.0f} ± {:.0f}", 100 * m.ipr.mean, 100 * m.ipr.std) : "-",
        fl ? fmt::format("{:.0f}", m.upload_bytes_per_robot_per_round) : "-",
        fl ? fmt::format("{:.0f}", m.download_bytes_per_robot_per_round) : "-");
  }
  md << fmt::format("| (untrained initial model) | {:.4f} | - | - | - |\n\n",
                    s.untrained_loss.mean)
     << fmt::format("Fed-EC's clusters against the environments: ARI {:.3f} ± {:.3f}.\n\n",
                    s.ari.mean, s.ari.std)
     << "| the paper's claim | on the mean | beyond one std | runs where it holds |\n"
     << "|---|---|---|---|\n";
  auto yes = [](bool b) { return b ? "yes" : "no"; };
  for (const ClaimCheck& c : s.claims) {
    md << fmt::format("| {} | {} | {} | {} of {} |\n", c.claim, yes(c.on_mean),
                      yes(c.beyond_one_std), c.runs_holding, c.runs);
  }
  md << "\nDBSCAN eps rules on each run's embeddings (eps / clusters / noise robots / ARI):\n\n"
     << "| run | auto | gap | silhouette | hand |\n|---|---|---|---|---|\n";
  const std::vector<std::string> rules = {"auto", "gap", "silhouette", "hand"};
  for (size_t k = 0; k < runs.size(); ++k) {
    std::string cells[4] = {"-", "-", "-", "-"};
    for (const json& e : runs[k]["clustering"].value("eps_rules", json::array())) {
      const auto at = std::find(rules.begin(), rules.end(), e["rule"].get<std::string>());
      if (at == rules.end()) continue;
      const size_t slot = static_cast<size_t>(at - rules.begin());
      cells[slot] = fmt::format("{:.3f} / {} / {} / {:.2f}", e["eps"].get<double>(),
                                e["clusters"].get<int>(), e["noise_robots"].get<int>(),
                                e["ari"].get<double>());
    }
    md << fmt::format("| {} | {} | {} | {} | {} |\n", s.runs[k], cells[0], cells[1], cells[2],
                      cells[3]);
  }
  md << "\n![loss per round, mean and one-std band](loss_band.png)\n";
  return md.str();
}

Status WriteSeedSummary(const SeedSummary& s, const std::vector<json>& runs,
                        const std::string& out_dir) {
  RETURN_IF_ERROR(base::MakeDirectories(out_dir));
  LineChart c;
  // Plain ASCII: OpenCV's Hershey fonts draw no "±".
  c.title = fmt::format("average validation loss per round over {} runs: mean, mean +- one std",
                        s.runs.size());
  c.x_label = "round (Local/Central: epoch)";
  c.y_label = "avg validation loss";
  int color = 0;
  for (const ModeSummary& m : s.modes) {
    Series mean{Label(m.mode), {}, {}, PaletteColor(color), true};
    Series lo{"", {}, {}, PaletteColor(color), false}, hi = lo;
    for (size_t k = 0; k < m.by_round.size(); ++k) {
      const double x = static_cast<double>(k + 1);
      mean.x.push_back(x), lo.x.push_back(x), hi.x.push_back(x);
      mean.y.push_back(m.by_round[k].mean);
      lo.y.push_back(m.by_round[k].mean - m.by_round[k].std);
      hi.y.push_back(m.by_round[k].mean + m.by_round[k].std);
    }
    c.series.push_back(mean), c.series.push_back(lo), c.series.push_back(hi);
    ++color;
  }
  RETURN_IF_ERROR(WriteLineChart(out_dir + "/loss_band.png", c));
  RETURN_IF_ERROR(
      base::WriteFileAtomically(out_dir + "/summary.md", SeedSummaryMarkdown(s, runs)));
  return base::WriteFileAtomically(out_dir + "/summary.json",
                                   SeedSummaryToJson(s).dump(2) + "\n");
}

}  // namespace fedec::experiment
