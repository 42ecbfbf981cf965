// `fedec synth`: writes a synthetic fleet dataset (tools/sim/fleet.h): one WayFAST-format
// dataset folder per robot plus fleet.json, or with --preview a contact sheet PNG.
#include <cstdio>
#include <string>

#include "common/base/config.h"
#include "common/base/files.h"
#include "nlohmann/json.hpp"
#include "tools/fedec/commands.h"
#include "tools/sim/fleet.h"
#include "tools/sim/preview.h"
#include "tools/sim/raw_log.h"

namespace fedec::tools {
namespace {

struct SynthFlags {
  sim::FleetSpec fleet;
  int64_t seed = 1;
  std::string out;
  std::string preview;
  int preview_frames = 4;
  int threads = 2;
  std::string json_path;
  bool raw_bags = false;
  int raw_bag_frames = 0;
};

int Fail(const Status& s) {
  std::fprintf(stderr, "fedec synth: %s\n", s.ToString().c_str());
  return 1;
}

// Parses the flags into `f`. Returns -1 to go on, or the exit code (--help, bad usage).
int ParseSynthFlags(int argc, char** argv, SynthFlags* out) {
  SynthFlags& f = *out;
  base::ConfigSchema schema(
      "fedec synth",
      "Render a synthetic robot fleet: one WayFAST-format dataset folder per robot (with "
      "BADGR actions and collision labels) and fleet.json naming each robot's environment "
      "(forest, park, parking) and whether it joins later. Deterministic for a seed.",
      /*with_config_file=*/false);
  schema.String("out", &f.out, "output folder (created); required unless --preview");
  schema.Int("robots", &f.fleet.robots, 0, 999, "robots that train from the start");
  schema.Int("new_robots", &f.fleet.new_robots, 0, 999, "robots that join later");
  schema.Int("samples_min", &f.fleet.samples_min, 1, 1000000, "fewest samples of a robot");
  schema.Int("samples_max", &f.fleet.samples_max, 1, 1000000, "most samples of a robot");
  schema.Int("height", &f.fleet.height, 16, 2048, "image height in pixels");
  schema.Int("width", &f.fleet.width, 16, 2048, "image width in pixels");
  schema.Int("seed", &f.seed, 0, INT64_MAX, "random seed; same seed, same bytes");
  schema.Int("threads", &f.threads, 1, 64, "robots rendered in parallel");
  schema.String("preview", &f.preview,
                "write a contact sheet PNG (frames of each environment beside their depth "
                "and labels) instead of, or besides, the fleet");
  schema.Int("preview_frames", &f.preview_frames, 1, 16, "frames per environment in --preview");
  schema.String("json", &f.json_path, "also write the results as JSON to this file");
  schema.Bool("raw_bags", &f.raw_bags,
              "also write each robot's raw log as a ROS 1 bag (odometry with GNSS/INS noise, "
              "commanded velocities, bumper, colour and depth images) with the simulator's "
              "labels of the same frames: OUT/raw/<id>/{recording.bag,camera.toml,truth/} and "
              "OUT/raw/fleet.json (docs/recordings.md)");
  schema.Int("raw_bag_frames", &f.raw_bag_frames, 0, 1000000,
             "frames in each raw log (0 = the robot's sample count)");
  StatusOr<base::CommandLine> cl = schema.Parse(argc, argv);
  if (!cl.ok()) {
    std::fprintf(stderr, "%s\n", cl.status().ToString().c_str());
    return 2;
  }
  if (cl->exit) return cl->exit_code;
  f.fleet.seed = static_cast<uint64_t>(f.seed);
  if (f.out.empty() && f.preview.empty()) {
    std::fprintf(stderr, "fedec synth: give --out DIR (or --preview PNG); see --help\n");
    return 2;
  }
  if (Status s = sim::ValidateFleetSpec(f.fleet); !s.ok()) {
    std::fprintf(stderr, "fedec synth: %s\n", s.ToString().c_str());
    return 2;
  }
  return -1;
}

Status WriteJson(const SynthFlags& f, const sim::FleetReport& report, size_t robots) {
  nlohmann::json j = {{"out", f.out},
                      {"robots", robots},
                      {"samples", report.samples},
                      {"seconds", report.seconds},
                      {"frames_per_s", report.frames_per_s},
                      {"threads", f.threads},
                      {"seed", f.fleet.seed},
                      {"fleet_json", base::JoinPath(f.out, "fleet.json")}};
  return base::WriteFileAtomically(f.json_path, j.dump(2) + "\n");
}

// OUT/raw/<id>/: each robot's raw log, its camera and its truth; OUT/raw/fleet.json names
// the truth folders as a fleet.
Status WriteRawBags(const SynthFlags& f) {
  const std::string raw = base::JoinPath(f.out, "raw");
  nlohmann::json fleet = {{"seed", f.fleet.seed},
                          {"height", f.fleet.height},
                          {"width", f.fleet.width},
                          {"environments", nlohmann::json::array()},
                          {"robots", nlohmann::json::array()}};
  for (sim::Environment e : sim::AllEnvironments()) {
    fleet["environments"].push_back(sim::EnvironmentName(e));
  }
  for (const sim::FleetRobot& r : sim::PlanFleet(f.fleet)) {
    sim::RobotDataOptions options;
    options.environment = r.environment;
    options.seed = r.seed;
    options.camera.height = f.fleet.height;
    options.camera.width = f.fleet.width;
    const std::string dir = base::JoinPath(raw, r.id);
    RETURN_IF_ERROR(base::MakeDirectories(dir));
    const int frames = f.raw_bag_frames > 0 ? f.raw_bag_frames : r.samples;
    ASSIGN_OR_RETURN(sim::RawLogReport log,
                     sim::WriteRawLog(options, {}, frames, base::JoinPath(dir, "recording.bag"),
                                      base::JoinPath(dir, "truth")));
    RETURN_IF_ERROR(base::WriteFileAtomically(base::JoinPath(dir, "camera.toml"), log.camera_toml));
    std::printf("%s  raw log: %d frames, %d episodes, %.1f s -> %s/recording.bag\n", r.id.c_str(),
                log.frames, log.episodes, log.duration_s, dir.c_str());
    fleet["robots"].push_back({{"id", r.id},
                               {"environment", sim::EnvironmentName(r.environment)},
                               {"joins_later", r.joins_later},
                               {"samples", log.frames},
                               {"dir", r.id + "/truth"},
                               {"seed", r.seed}});
  }
  return base::WriteFileAtomically(base::JoinPath(raw, "fleet.json"), fleet.dump(2) + "\n");
}

}  // namespace

int RunSynth(int argc, char** argv) {
  SynthFlags f;
  if (const int rc = ParseSynthFlags(argc, argv, &f); rc >= 0) return rc;
  if (!f.preview.empty()) {
    if (Status s = sim::WriteContactSheet(f.preview, f.fleet, f.preview_frames); !s.ok()) {
      return Fail(s);
    }
    std::printf("wrote contact sheet %s\n", f.preview.c_str());
    if (f.out.empty()) return 0;
  }
  int last_percent = -1;
  auto progress = [&](int done, int total) {
    const int percent = 100 * done / total;
    if (percent / 10 != last_percent / 10 || done == total) {
      std::fprintf(stderr, "\rfedec synth: %d/%d samples (%d%%)", done, total, percent);
      if (done == total) std::fprintf(stderr, "\n");
      last_percent = percent;
    }
  };
  StatusOr<sim::FleetReport> report = sim::WriteFleet(f.out, f.fleet, f.threads, progress);
  if (!report.ok()) return Fail(report.status());
  const auto robots = sim::PlanFleet(f.fleet);
  for (const auto& r : robots) {
    std::printf("%s  %-8s %5d samples%s\n", r.id.c_str(), sim::EnvironmentName(r.environment),
                r.samples, r.joins_later ? "  (joins later)" : "");
  }
  std::printf("wrote %d samples of %d robots to %s in %.1f s (%.0f frames/s, %d threads)\n",
              report->samples, static_cast<int>(robots.size()), f.out.c_str(), report->seconds,
              report->frames_per_s, f.threads);
  if (f.raw_bags) {
    if (Status s = WriteRawBags(f); !s.ok()) return Fail(s);
  }
  if (!f.json_path.empty()) {
    if (Status s = WriteJson(f, *report, robots.size()); !s.ok()) return Fail(s);
  }
  return 0;
}

}  // namespace fedec::tools
