// `fedec import`: a robot's own ROS 1 recordings (bags) into a WayFAST-format dataset
// folder with WayFAST's self-supervised labels (common/recording/bag_import.h). Parses
// the flags (or a TOML file), runs each bag into an ImportReport, prints and writes them.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "common/base/config.h"
#include "common/base/files.h"
#include "common/recording/bag_import.h"
#include "common/recording/import_manifest.h"
#include "fmt/format.h"
#include "nlohmann/json.hpp"
#include "tools/fedec/commands.h"

namespace fedec::tools {
namespace {

constexpr double kUnset = NAN;

struct ImportFlags {
  recording::ImportOptions options;
  std::string out;
  bool new_only = false;
  std::string json_path;
  int64_t width = 0, height = 0;
  double fx = kUnset, fy = kUnset, cx = kUnset, cy = kUnset;
  double x_m = kUnset, y_m = kUnset, z_m = kUnset;
  double roll_deg = kUnset, pitch_deg = kUnset, yaw_deg = kUnset;
};

void AddCameraKeys(base::ConfigSchema& schema, ImportFlags& f) {
  schema.Int("camera.width", &f.width, 0, 16384, "width of the recorded colour images (px)");
  schema.Int("camera.height", &f.height, 0, 16384, "height of the recorded colour images (px)");
  schema.Double("camera.fx", &f.fx, 1e-6, 1e9, "focal length x (px; CameraInfo K[0])");
  schema.Double("camera.fy", &f.fy, 1e-6, 1e9, "focal length y (px; CameraInfo K[4])");
  schema.Double("camera.cx", &f.cx, -1e9, 1e9, "principal point x (px; CameraInfo K[2])");
  schema.Double("camera.cy", &f.cy, -1e9, 1e9, "principal point y (px; CameraInfo K[5])");
  schema.Double("camera.x_m", &f.x_m, -100, 100, "camera position on base_link, forward (m)");
  schema.Double("camera.y_m", &f.y_m, -100, 100, "camera position on base_link, left (m)");
  schema.Double("camera.z_m", &f.z_m, -100, 100, "camera height above the ground (m)");
  schema.Double("camera.roll_deg", &f.roll_deg, -180, 180, "camera roll on base_link (deg)");
  schema.Double("camera.pitch_deg", &f.pitch_deg, -90, 90,
                "camera pitch on base_link (deg; positive looks down)");
  schema.Double("camera.yaw_deg", &f.yaw_deg, -180, 180, "camera yaw on base_link (deg)");
}

void AddImportKeys(base::ConfigSchema& schema, ImportFlags& f) {
  recording::ImportOptions& o = f.options;
  schema.String("out", &f.out, "dataset folder to write (required)");
  schema.Bool("append", &o.append, "add the bags' frames to the folder's existing data.csv");
  schema.Bool("new_only", &f.new_only,
              "skip bags already in OUT/imported_bags.txt (same path, size and time)");
  schema.String("topics.color", &o.topics.color, "colour images (Image or CompressedImage)");
  schema.String("topics.depth", &o.topics.depth,
                "depth images registered to the colour camera (Image or CompressedImage)");
  schema.String("topics.pose", &o.topics.pose,
                "odometry or state estimate (Odometry, PoseStamped, PoseWithCovarianceStamped)");
  schema.String("topics.command", &o.topics.command, "commanded velocity (Twist, TwistStamped)");
  schema.String("topics.collision", &o.topics.collision,
                "collision signal (std_msgs/Bool); when set, BADGR's columns are written");
  schema.Int("out_width", &o.out_width, 0, 16384, "output image width (0 = as recorded)");
  schema.Int("out_height", &o.out_height, 0, 16384, "output image height (0 = as recorded)");
  schema.Double("horizon_s", &o.horizon_s, 0.1, 60, "future path painted into each image (s)");
  schema.Double("min_frame_interval_s", &o.min_frame_interval_s, 0, 3600,
                "keep at most one frame per this many seconds (0 = every frame)");
  schema.Double("depth_sync_tolerance_s", &o.depth_sync_tolerance_s, 0, 1,
                "largest time between a colour image and its depth image (s)");
  schema.Double("track_width_m", &o.path.track_width_m, 0.01, 10, "robot footprint width (m)");
  schema.Double("collision_reach_m", &o.collision_reach_m, 0, 10,
                "with topics.collision: the stretch ahead of where the signal fires that is "
                "painted untraversable, mu = nu = 0 (m; 0 = none)");
  schema.Double("mhe.window_s", &o.mhe.window_s, 0.2, 60, "moving-horizon window (s)");
  schema.Double("mhe.rate_hz", &o.trajectory.rate_hz, 1, 100, "estimator grid rate (Hz)");
  schema.Double("mhe.position_sigma_m", &o.mhe.position_sigma_m, 1e-4, 10,
                "noise of the pose topic's position (m)");
  schema.Double("mhe.yaw_sigma_rad", &o.mhe.yaw_sigma_rad, 1e-5, 3,
                "noise of the pose topic's heading (rad)");
  schema.Double("max_pose_gap_s", &o.trajectory.max_gap_s, 0.01, 3600,
                "a longer gap in the pose topic splits the recording");
  schema.Int("badgr.horizon", &o.badgr_horizon, 1, 64, "BADGR planning steps per sample");
  schema.Double("badgr.step_s", &o.badgr_step_s, 0.01, 10, "BADGR planning step (s)");
  schema.Int("png_compression", &o.png_compression, 0, 9, "zlib level of the PNG files");
  schema.String("json", &f.json_path, "also write the reports as JSON to this file");
}

// The camera model from the keys, or an error naming every key still unset.
Status FillCamera(ImportFlags& f) {
  std::vector<std::string> missing;
  const auto need = [&](bool unset, const char* key) {
    if (unset)
      missing.push_back(fmt::format("{} (--{})", key, [&] {
        std::string flag = key;
        for (char& c : flag) c = (c == '.' || c == '_') ? '-' : c;
        return flag;
      }()));
  };
  need(f.width == 0, "camera.width");
  need(f.height == 0, "camera.height");
  for (auto [v, key] : {std::pair{f.fx, "camera.fx"},
                        {f.fy, "camera.fy"},
                        {f.cx, "camera.cx"},
                        {f.cy, "camera.cy"},
                        {f.x_m, "camera.x_m"},
                        {f.y_m, "camera.y_m"},
                        {f.z_m, "camera.z_m"},
                        {f.roll_deg, "camera.roll_deg"},
                        {f.pitch_deg, "camera.pitch_deg"},
                        {f.yaw_deg, "camera.yaw_deg"}}) {
    need(std::isnan(v), key);
  }
  if (!missing.empty()) {
    return InvalidArgumentError(fmt::format(
        "the camera is not fully described: set {} with flags or in the --config TOML file "
        "([camera] table)",
        fmt::join(missing, ", ")));
  }
  constexpr double kDeg = M_PI / 180;
  f.options.intrinsics = {
      static_cast<int>(f.width), static_cast<int>(f.height), f.fx, f.fy, f.cx, f.cy};
  f.options.extrinsics = {f.x_m,           f.y_m, f.z_m, f.roll_deg * kDeg, f.pitch_deg * kDeg,
                          f.yaw_deg * kDeg};
  return OkStatus();
}

nlohmann::json ReportJson(const recording::ImportReport& r) {
  return {{"bag", r.bag},
          {"duration_s", r.duration_s},
          {"segments", r.segments},
          {"images", r.images},
          {"frames_written", r.frames_written},
          {"skipped_no_pose", r.skipped_no_pose},
          {"skipped_no_depth", r.skipped_no_depth},
          {"skipped_interval", r.skipped_interval},
          {"dataset_rows", r.dataset_rows},
          {"mean_mu", r.mean_mu},
          {"mean_nu", r.mean_nu},
          {"mu_observed_share", r.mu_observed_share},
          {"nu_observed_share", r.nu_observed_share},
          {"badgr_columns", r.badgr_columns}};
}

// The bags named by the arguments: a file as it is, a folder as its *.bag files in name
// order (a recording still open is NAME.bag.active and is left out).
StatusOr<std::vector<std::string>> ExpandBags(const std::vector<std::string>& args) {
  std::vector<std::string> bags;
  for (const std::string& a : args) {
    std::error_code ec;
    if (!std::filesystem::is_directory(a, ec)) {
      bags.push_back(a);
      continue;
    }
    std::vector<std::string> inside;
    for (const auto& entry : std::filesystem::directory_iterator(a, ec)) {
      if (entry.is_regular_file() && entry.path().extension() == ".bag") {
        inside.push_back(entry.path().string());
      }
    }
    if (ec) return UnavailableError(fmt::format("listing bag folder '{}': {}", a, ec.message()));
    std::sort(inside.begin(), inside.end());
    bags.insert(bags.end(), inside.begin(), inside.end());
  }
  return bags;
}

// Imports every bag in turn (the second on appending); returns the JSON of the run.
StatusOr<nlohmann::json> ImportAll(ImportFlags& f, const std::vector<std::string>& args) {
  ASSIGN_OR_RETURN(std::vector<std::string> bags, ExpandBags(args));
  ASSIGN_OR_RETURN(recording::ImportManifest manifest, recording::ImportManifest::Load(f.out));
  nlohmann::json reports = nlohmann::json::array(), skipped = nlohmann::json::array();
  for (const std::string& bag : bags) {
    ASSIGN_OR_RETURN(recording::BagIdentity id, recording::IdentifyBag(bag));
    if (f.new_only && manifest.Contains(id)) {
      skipped.push_back(bag);
      continue;
    }
    int last_percent = -1;
    auto progress = [&](uint64_t done, uint64_t total) {
      const int percent = total ? static_cast<int>(100 * done / total) : 100;
      if (percent == last_percent) return;
      last_percent = percent;
      std::fprintf(stderr, "\rfedec import: %s %3d%% (%llu/%llu messages)", bag.c_str(), percent,
                   static_cast<unsigned long long>(done), static_cast<unsigned long long>(total));
      if (done == total) std::fprintf(stderr, "\n");
    };
    ASSIGN_OR_RETURN(recording::ImportReport r,
                     recording::ImportBag(bag, f.out, f.options, progress));
    RETURN_IF_ERROR(manifest.Add(id));
    std::fprintf(stderr,
                 "fedec import: %s: %zu frames written (%zu without pose, %zu without depth), "
                 "%zu rows in %s; mean mu %.3f nu %.3f\n",
                 bag.c_str(), r.frames_written, r.skipped_no_pose, r.skipped_no_depth,
                 r.dataset_rows, f.out.c_str(), r.mean_mu, r.mean_nu);
    reports.push_back(ReportJson(r));
    f.options.append = true;  // Every later bag adds to the same folder.
  }
  return nlohmann::json{
      {"out", f.out}, {"imports", reports}, {"skipped_already_imported", skipped}};
}

}  // namespace

int RunImport(int argc, char** argv) {
  ImportFlags f;
  base::ConfigSchema schema(
      "fedec import",
      "Import a robot's ROS 1 bags (colour + depth images, odometry or a state estimate, "
      "commanded velocities) into a WayFAST-format dataset folder with WayFAST's "
      "self-supervised labels: mu, nu by moving-horizon estimation over 2 s at 10 Hz and the "
      "future path projected into each image through the camera's intrinsics and its pose "
      "on the robot; with a collision topic, BADGR's action/collision/done columns. Every "
      "key can also come from the --config TOML file. Bags are positional arguments.");
  AddImportKeys(schema, f);
  AddCameraKeys(schema, f);
  schema.AllowPositionals("BAG", "ROS 1 bag files, or folders of *.bag files, imported in order");
  StatusOr<base::CommandLine> cl = schema.Parse(argc, argv);
  if (!cl.ok()) {
    std::fprintf(stderr, "%s\n", cl.status().ToString().c_str());
    return 2;
  }
  if (cl->exit) return cl->exit_code;
  if (f.out.empty() || cl->positionals.empty()) {
    std::fprintf(stderr, "fedec import: give --out DIR and at least one BAG; see --help\n");
    return 2;
  }
  if (Status s = FillCamera(f); !s.ok()) {
    std::fprintf(stderr, "fedec import: %s\n", s.ToString().c_str());
    return 2;
  }
  StatusOr<nlohmann::json> out = ImportAll(f, cl->positionals);
  if (!out.ok()) {
    std::fprintf(stderr, "fedec import: %s\n", out.status().ToString().c_str());
    return 1;
  }
  std::printf("%s\n", out->dump(2).c_str());
  if (!f.json_path.empty()) {
    if (Status s = base::WriteFileAtomically(f.json_path, out->dump(2) + "\n"); !s.ok()) {
      std::fprintf(stderr, "fedec import: %s\n", s.ToString().c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace fedec::tools
