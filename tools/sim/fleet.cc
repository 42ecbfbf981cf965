#include "tools/sim/fleet.h"

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "common/base/check.h"
#include "common/base/files.h"
#include "common/data/dataset_writer.h"
#include "tools/sim/robot_data.h"
#include "fmt/format.h"
#include "nlohmann/json.hpp"

namespace fedec::sim {

Status ValidateFleetSpec(const FleetSpec& s) {
  if (s.robots < 0 || s.new_robots < 0 || s.robots + s.new_robots < 1 ||
      s.robots + s.new_robots > 999) {
    return InvalidArgumentError(
        fmt::format("fleet of {} + {} robots: want 1..999 robots in all", s.robots, s.new_robots));
  }
  if (s.samples_min < 1 || s.samples_max < s.samples_min) {
    return InvalidArgumentError(
        fmt::format("samples range [{}, {}] is empty or below 1", s.samples_min, s.samples_max));
  }
  if (s.height < 16 || s.width < 16 || s.height > 2048 || s.width > 2048) {
    return InvalidArgumentError(
        fmt::format("image size {}x{} is outside 16..2048", s.height, s.width));
  }
  return OkStatus();
}

std::vector<FleetRobot> PlanFleet(const FleetSpec& spec) {
  CHECK_OK(ValidateFleetSpec(spec));
  Rng rng(spec.seed);
  std::vector<FleetRobot> robots;
  const auto envs = AllEnvironments();
  const int total = spec.robots + spec.new_robots;
  for (int i = 0; i < total; ++i) {
    const bool later = i >= spec.robots;
    const int env_index = later ? (i - spec.robots) % 3 : i % 3;
    FleetRobot r;
    r.id = fmt::format("robot-{:02d}", i + 1);
    r.environment = envs[env_index];
    r.samples = static_cast<int>(rng.Int(spec.samples_min, spec.samples_max));
    r.joins_later = later;
    r.seed = rng.Next();
    robots.push_back(r);
  }
  return robots;
}

namespace {

Status WriteRobot(const std::string& out_dir, const FleetSpec& spec, const FleetRobot& robot,
                  const std::function<void()>& on_sample) {
  RobotDataOptions options;
  options.environment = robot.environment;
  options.seed = robot.seed;
  options.camera.height = spec.height;
  options.camera.width = spec.width;
  RobotDataGenerator generator(options);
  ASSIGN_OR_RETURN(auto writer, data::DatasetWriter::Create(base::JoinPath(out_dir, robot.id)));
  for (int i = 0; i < robot.samples; ++i) {
    RETURN_IF_ERROR(writer->Append(generator.Next().sample));
    on_sample();
  }
  return writer->Finish();
}

std::string FleetJson(const FleetSpec& spec, const std::vector<FleetRobot>& robots) {
  nlohmann::json j;
  j["seed"] = spec.seed;
  j["height"] = spec.height;
  j["width"] = spec.width;
  j["environments"] = nlohmann::json::array();
  for (Environment e : AllEnvironments()) j["environments"].push_back(EnvironmentName(e));
  j["robots"] = nlohmann::json::array();
  for (const FleetRobot& r : robots) {
    j["robots"].push_back({{"id", r.id},
                           {"environment", EnvironmentName(r.environment)},
                           {"joins_later", r.joins_later},
                           {"samples", r.samples},
                           {"dir", r.id},
                           {"seed", r.seed}});
  }
  return j.dump(2) + "\n";
}

}  // namespace

StatusOr<FleetReport> WriteFleet(const std::string& out_dir, const FleetSpec& spec, int threads,
                                 const FleetProgress& progress) {
  RETURN_IF_ERROR(ValidateFleetSpec(spec));
  RETURN_IF_ERROR(base::MakeDirectories(out_dir));
  const std::vector<FleetRobot> robots = PlanFleet(spec);
  int total = 0;
  for (const FleetRobot& r : robots) total += r.samples;
  const auto start = std::chrono::steady_clock::now();
  std::atomic<size_t> next{0};
  std::mutex mu;
  int done = 0;
  Status first_error;
  auto on_sample = [&] {
    std::lock_guard<std::mutex> lock(mu);
    ++done;
    if (progress) progress(done, total);
  };
  auto worker = [&] {
    for (size_t i = next++; i < robots.size(); i = next++) {
      Status s = WriteRobot(out_dir, spec, robots[i], on_sample);
      std::lock_guard<std::mutex> lock(mu);
      if (!s.ok() && first_error.ok()) first_error = s.WithContext("robot " + robots[i].id);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, threads); ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  RETURN_IF_ERROR(first_error);
  RETURN_IF_ERROR(
      base::WriteFileAtomically(base::JoinPath(out_dir, "fleet.json"), FleetJson(spec, robots)));
  FleetReport report;
  report.samples = total;
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report.frames_per_s = report.seconds > 0 ? total / report.seconds : 0;
  return report;
}

}  // namespace fedec::sim
