#include "common/recording/bag_import.h"

#include <deque>
#include <memory>
#include <optional>

#include "common/data/dataset_writer.h"
#include "common/recording/badgr_columns.h"
#include "common/recording/image_decode.h"
#include "common/recording/motion_log.h"
#include "fmt/format.h"
#include "opencv2/imgproc.hpp"

namespace fedec::recording {
namespace {

const std::vector<std::string> kImageTypes = {"sensor_msgs/Image", "sensor_msgs/CompressedImage"};

struct Stamped {
  int64_t stamp_ns = 0;
  cv::Mat image;
};

StatusOr<Stamped> Decode(const BagMessage& message, int64_t time_ns, bool depth) {
  Stamped out;
  if (const auto* raw = std::get_if<RawImage>(&message)) {
    out.stamp_ns = raw->stamp_ns > 0 ? raw->stamp_ns : time_ns;
    ASSIGN_OR_RETURN(out.image, depth ? DecodeDepth(*raw) : DecodeColor(*raw));
  } else if (const auto* packed = std::get_if<CompressedImage>(&message)) {
    out.stamp_ns = packed->stamp_ns > 0 ? packed->stamp_ns : time_ns;
    ASSIGN_OR_RETURN(out.image, depth ? DecodeDepth(*packed) : DecodeColor(*packed));
  } else {
    return InvalidArgumentError("not an image message");
  }
  return out;
}

// Pairs each colour image with the depth image nearest in time within the tolerance;
// both streams arrive in bag-time order.
class FramePairer {
 public:
  using Sink = std::function<Status(const Stamped& color, const Stamped* depth)>;
  FramePairer(int64_t tolerance_ns, Sink sink) : tolerance_ns_(tolerance_ns), sink_(sink) {}

  Status AddColor(Stamped s) {
    colors_.push_back(std::move(s));
    return Drain(false);
  }
  Status AddDepth(Stamped s) {
    depths_.push_back(std::move(s));
    return Drain(false);
  }
  Status Finish() { return Drain(true); }

 private:
  Status Drain(bool at_end) {
    while (!colors_.empty()) {
      const Stamped& c = colors_.front();
      const Stamped* best = nullptr;
      for (const Stamped& d : depths_) {
        const int64_t gap = std::abs(d.stamp_ns - c.stamp_ns);
        if (gap <= tolerance_ns_ && (!best || gap < std::abs(best->stamp_ns - c.stamp_ns))) {
          best = &d;
        }
      }
      const bool later_depth =
          !depths_.empty() && depths_.back().stamp_ns > c.stamp_ns + tolerance_ns_;
      if (!best && !later_depth && !at_end) return OkStatus();  // Its depth may come.
      RETURN_IF_ERROR(sink_(c, best));
      const int64_t keep_from = c.stamp_ns - tolerance_ns_;
      colors_.pop_front();
      while (!depths_.empty() && depths_.front().stamp_ns < keep_from) depths_.pop_front();
    }
    while (depths_.size() > 64) depths_.pop_front();  // A depth stream without colour.
    return OkStatus();
  }

  int64_t tolerance_ns_;
  Sink sink_;
  std::deque<Stamped> colors_, depths_;
};

class FrameLabeller {
 public:
  FrameLabeller(const ImportOptions& o, const TractionTrack& track, const MotionLog& motion,
                const CameraModel& camera, data::DatasetWriter& writer, ImportReport& report)
      : o_(o),
        track_(track),
        motion_(motion),
        origin_ns_(motion.origin_ns),
        camera_(camera),
        writer_(writer),
        report_(report) {}

  Status Label(const Stamped& color, const Stamped* depth) {
    ++report_.images;
    const std::string when = FormatRosTime(color.stamp_ns);
    if (!depth) return ++report_.skipped_no_depth, OkStatus();
    const double t = SecondsSince(origin_ns_, color.stamp_ns);
    const TrajectorySegment* segment = track_.SegmentAt(t);
    if (!segment) return ++report_.skipped_no_pose, OkStatus();
    if (last_t_ && t - *last_t_ < o_.min_frame_interval_s) {
      return ++report_.skipped_interval, OkStatus();
    }
    const CameraIntrinsics& k = o_.intrinsics;
    if (color.image.cols != k.width || color.image.rows != k.height) {
      return InvalidArgumentError(fmt::format(
          "colour image on {} at {} is {}x{}; the camera intrinsics are for {}x{}", o_.topics.color,
          when, color.image.cols, color.image.rows, k.width, k.height));
    }
    data::Sample s;
    const cv::Size out(camera_.intrinsics().width, camera_.intrinsics().height);
    s.color = color.image;
    if (s.color.size() != out) cv::resize(color.image, s.color, out, 0, 0, cv::INTER_AREA);
    s.depth = depth->image;
    if (s.depth.size() != out) cv::resize(depth->image, s.depth, out, 0, 0, cv::INTER_NEAREST);
    PathLabelImages labels =
        PaintPathLabels(camera_, track_.FuturePath(*segment, t, o_.horizon_s, StopReachM()),
                        s.depth, o_.path);
    s.path = labels.path;
    s.mu = labels.mu;
    s.nu = labels.nu;
    if (!o_.topics.collision.empty()) {
      const BadgrTiming timing{o_.badgr_horizon, o_.badgr_step_s, o_.trajectory.command_timeout_s};
      BadgrColumns b =
          MakeBadgrColumns(motion_.commands, motion_.collisions, t, segment->t_end_s(), timing);
      s.actions = std::move(b.actions);
      s.collision = std::move(b.collision);
      s.done = std::move(b.done);
    }
    RETURN_IF_ERROR(
        writer_.Append(s).WithContext(fmt::format("frame on {} at {}", o_.topics.color, when)));
    last_t_ = t;
    ++report_.frames_written;
    report_.frame_stamps_ns.push_back(color.stamp_ns);
    return OkStatus();
  }

 private:
  // Without a collision signal nothing marks where the robot stopped against something.
  double StopReachM() const { return o_.topics.collision.empty() ? 0 : o_.collision_reach_m; }

  const ImportOptions& o_;
  const TractionTrack& track_;
  const MotionLog& motion_;
  int64_t origin_ns_;
  const CameraModel& camera_;
  data::DatasetWriter& writer_;
  ImportReport& report_;
  std::optional<double> last_t_;
};

void Summarise(const TractionTrack& track, ImportReport& report) {
  report.segments = track.segments();
  report.traction = track.Samples();
  double mu = 0, nu = 0, mu_seen = 0, nu_seen = 0;
  for (const TractionTrack::Sample& s : report.traction) {
    mu += s.estimate.mu;
    nu += s.estimate.nu;
    mu_seen += s.estimate.mu_observed;
    nu_seen += s.estimate.nu_observed;
  }
  const double n = std::max<double>(1, static_cast<double>(report.traction.size()));
  report.mean_mu = mu / n, report.mean_nu = nu / n;
  report.mu_observed_share = mu_seen / n, report.nu_observed_share = nu_seen / n;
}

StatusOr<CameraModel> OutputCamera(const ImportOptions& o) {
  ASSIGN_OR_RETURN(CameraModel camera, CameraModel::Create(o.intrinsics, o.extrinsics));
  const int w = o.out_width > 0 ? o.out_width : o.intrinsics.width;
  const int h = o.out_height > 0 ? o.out_height : o.intrinsics.height;
  return w == o.intrinsics.width && h == o.intrinsics.height ? camera : camera.Resized(w, h);
}

}  // namespace

StatusOr<ImportReport> ImportBag(const std::string& bag_path, const std::string& out_dir,
                                 const ImportOptions& o, const ImportProgress& progress) {
  ASSIGN_OR_RETURN(CameraModel camera, OutputCamera(o));
  ASSIGN_OR_RETURN(std::unique_ptr<Ros1BagReader> bag, Ros1BagReader::Open(bag_path));
  const BagSummary summary = bag->Summary();
  RETURN_IF_ERROR(CheckTopic(summary, o.topics.color, kImageTypes, "colour image"));
  RETURN_IF_ERROR(CheckTopic(summary, o.topics.depth, kImageTypes, "depth image"));
  ImportReport report;
  report.bag = bag_path;
  report.duration_s = SecondsSince(summary.begin_ns, summary.end_ns);
  report.badgr_columns = !o.topics.collision.empty();
  ASSIGN_OR_RETURN(MotionLog motion,
                   ReadMotionLog(*bag, {o.topics.pose, o.topics.command, o.topics.collision}));
  report.origin_ns = motion.origin_ns;
  uint64_t total = 0, done = 0;
  for (const TopicInfo& t : summary.topics) total += t.messages;
  done = motion.poses.size() + motion.commands.size() + motion.collisions.size();
  if (progress) progress(done, total);
  const TractionTrack track = TractionTrack::Build(
      ResampleTrajectory(motion.poses, motion.commands, motion.collisions, o.trajectory), o.mhe,
      o.center_window);
  Summarise(track, report);
  ASSIGN_OR_RETURN(std::unique_ptr<data::DatasetWriter> writer,
                   o.append ? data::DatasetWriter::OpenForAppend(out_dir, o.png_compression)
                            : data::DatasetWriter::Create(out_dir, o.png_compression));
  FrameLabeller labeller(o, track, motion, camera, *writer, report);
  FramePairer pairer(static_cast<int64_t>(o.depth_sync_tolerance_s * 1e9),
                     [&](const Stamped& c, const Stamped* d) { return labeller.Label(c, d); });
  RETURN_IF_ERROR(bag->ForEach(
      {o.topics.color, o.topics.depth},
      [&](const std::string& topic, int64_t time_ns, const BagMessage& message) -> Status {
        const bool is_depth = topic == o.topics.depth;
        ASSIGN_OR_RETURN(Stamped s, Decode(message, time_ns, is_depth));
        if (progress && (++done % 16 == 0 || done == total)) progress(done, total);
        return is_depth ? pairer.AddDepth(std::move(s)) : pairer.AddColor(std::move(s));
      }));
  RETURN_IF_ERROR(pairer.Finish());
  if (progress) progress(total, total);
  report.dataset_rows = writer->size();
  RETURN_IF_ERROR(writer->Finish().WithContext("writing the dataset index of " + out_dir));
  return report;
}

}  // namespace fedec::recording
