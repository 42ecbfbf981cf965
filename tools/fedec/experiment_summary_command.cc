// `fedec experiment summary --runs A.json,B.json,... --out DIR`: Table I over several
// experiment runs (seeds) as mean +- std, the loss band figure and the paper's claims
// (tools/experiment/seed_summary.h).
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "common/base/config.h"
#include "common/base/files.h"
#include "tools/experiment/seed_summary.h"
#include "tools/fedec/commands.h"

namespace fedec::tools {

int RunExperimentSummary(int argc, char** argv) {
  std::string runs_list, out;
  base::ConfigSchema schema(
      "fedec experiment summary",
      "Summarize several `fedec experiment` runs (one per fleet seed and initial-model "
      "seed): Table I as mean +- sample std per mode, bytes per robot per round, the eps "
      "rules per run, the paper's claims (on the mean, beyond one std, per run) and the "
      "per-round loss as mean and band. Writes summary.md, summary.json and loss_band.png.",
      /*with_config_file=*/false);
  schema.String("runs", &runs_list, "comma-separated experiment.json files");
  schema.String("out", &out, "output folder");
  StatusOr<base::CommandLine> cl = schema.Parse(argc, argv);
  if (!cl.ok()) {
    std::fprintf(stderr, "%s\n", cl.status().ToString().c_str());
    return 2;
  }
  if (cl->exit) return cl->exit_code;
  if (runs_list.empty() || out.empty()) {
    std::fprintf(stderr, "fedec experiment summary: give --runs and --out; see --help\n");
    return 2;
  }
  std::vector<nlohmann::json> runs;
  std::stringstream in(runs_list);
  for (std::string path; std::getline(in, path, ',');) {
    if (path.empty()) continue;
    StatusOr<std::string> text = base::ReadFile(path);
    nlohmann::json j = text.ok() ? nlohmann::json::parse(*text, nullptr, false) : nlohmann::json();
    if (!text.ok() || j.is_discarded()) {
      std::fprintf(stderr, "fedec experiment summary: %s is not a readable JSON file\n",
                   path.c_str());
      return 1;
    }
    runs.push_back(std::move(j));
  }
  StatusOr<experiment::SeedSummary> summary = experiment::SummarizeSeeds(runs);
  Status s = summary.status();
  if (s.ok()) s = experiment::WriteSeedSummary(*summary, runs, out);
  if (!s.ok()) {
    std::fprintf(stderr, "fedec experiment summary: %s\n", s.ToString().c_str());
    return 1;
  }
  std::printf("%s", experiment::SeedSummaryMarkdown(*summary, runs).c_str());
  return 0;
}

}  // namespace fedec::tools
