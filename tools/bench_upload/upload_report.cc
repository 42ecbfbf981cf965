#include "tools/bench_upload/upload_report.h"

namespace fedec::bench_upload {

TransferRecord NamedRecord(std::string what, std::string model, std::string codec) {
  TransferRecord t;
  t.what = std::move(what);
  t.model = std::move(model);
  t.codec = std::move(codec);
  return t;
}

double GoodputMbps(uint64_t bytes, double seconds) {
  return seconds > 0 ? double(bytes) * 8 / seconds / 1e6 : 0.0;
}

nlohmann::json TransferJson(const TransferRecord& t, double rate_mbps) {
  const double goodput = GoodputMbps(t.bytes, t.seconds);
  return {{"what", t.what},
          {"model", t.model},
          {"codec", t.codec},
          {"link", t.link},
          {"bytes", t.bytes},
          {"wire_bytes", t.wire_bytes},
          {"parts", t.parts},
          {"seconds", t.seconds},
          {"goodput_mbps", goodput},
          {"goodput_error_pct", rate_mbps > 0 ? (goodput / rate_mbps - 1) * 100 : 0.0},
          {"link_goodput_mbps", GoodputMbps(t.bytes, t.sending_seconds)},
          {"commit_s", t.seconds - t.sending_seconds},
          {"wire_mbps", GoodputMbps(t.wire_bytes, t.seconds)},
          {"prepare_cpu_s", t.prepare_cpu_s},
          {"link_wait_s", t.link_wait_s},
          {"window_stall_s", t.window_stall_s},
          {"verdict", t.verdict},
          {"whole_bytes", t.counted_bytes()},
          {"extrapolated_seconds",
           t.whole_bytes > 0 && t.bytes > 0
               ? nlohmann::json(t.seconds * double(t.whole_bytes) / double(t.bytes))
               : nlohmann::json(nullptr)}};
}

std::optional<TransferRecord> BestFedecTransfer(const ReportInputs& in, const std::string& model) {
  std::optional<TransferRecord> best;
  for (const TransferRecord& t : in.transfers) {
    if (t.what != "fedec" || t.model != model) continue;
    auto cost = in.val_loss_cost_pct.find(t.codec);
    if (cost == in.val_loss_cost_pct.end() || cost->second > in.max_val_loss_cost_pct) continue;
    if (!best || t.bytes < best->bytes) best = t;
  }
  return best;
}

namespace {

std::optional<TransferRecord> RawRosbag(const ReportInputs& in) {
  for (const TransferRecord& t : in.transfers) {
    if (t.what == "raw" && t.model == "rosbag") return t;
  }
  return std::nullopt;
}

nlohmann::json PaperJson() {
  const PaperTableII p;
  return {{"rosbag_bytes", p.rosbag_bytes},
          {"rosbag_seconds", p.rosbag_seconds},
          {"rosbag_goodput_mbps", p.rosbag_bytes * 8 / p.rosbag_seconds / 1e6},
          {"weights_bytes", p.weights_bytes},
          {"weights_seconds", p.weights_seconds},
          {"weights_goodput_mbps", p.weights_bytes * 8 / p.weights_seconds / 1e6},
          {"ratio_raw_over_fedec", p.ratio}};
}

}  // namespace

nlohmann::json UploadReportJson(const ReportInputs& in) {
  nlohmann::json out = {{"rate_mbps", in.rate_mbps},
                        {"transfers", nlohmann::json::array()},
                        {"paper", PaperJson()},
                        {"max_val_loss_cost_pct", in.max_val_loss_cost_pct},
                        {"val_loss_cost_pct", in.val_loss_cost_pct},
                        {"val_loss_cost_source", in.val_loss_cost_source}};
  double prepare_cpu_s = 0, link_idle_s = in.startup_s, link_seconds = 0;
  for (const TransferRecord& t : in.transfers) {
    out["transfers"].push_back(TransferJson(t, in.rate_mbps));
    prepare_cpu_s += t.prepare_cpu_s;
    link_idle_s += t.link_wait_s + t.window_stall_s;
    link_seconds += t.seconds + t.link_wait_s;
  }
  out["cpu"] = {{"prepare_cpu_s", prepare_cpu_s},
                {"startup_idle_s", in.startup_s},
                {"link_idle_s", link_idle_s},
                {"link_busy_s", link_seconds}};
  const std::optional<TransferRecord> raw = RawRosbag(in);
  const std::optional<TransferRecord> best = BestFedecTransfer(in, in.paper_scale_model);
  out["best_codec"] = best ? nlohmann::json(best->codec) : nlohmann::json(nullptr);
  out["ratio_raw_over_fedec"] = raw && best
                                    ? nlohmann::json(double(raw->counted_bytes()) /
                                                     double(best->bytes))
                                    : nlohmann::json(nullptr);
  nlohmann::json ratios = nlohmann::json::object();
  for (const TransferRecord& t : in.transfers) {
    if (t.what != "fedec" || !raw) continue;
    ratios[t.model + "/" + t.codec] = double(raw->counted_bytes()) / double(t.bytes);
  }
  out["ratio_raw_over_each"] = ratios;
  if (best) {
    out["paper_rosbag_over_best"] = PaperTableII().rosbag_bytes / double(best->bytes);
  }
  out["tbf_reference"] = nlohmann::json::array();
  for (const TransferRecord& t : in.tbf_reference) {
    out["tbf_reference"].push_back(TransferJson(t, in.rate_mbps));
  }
  if (!in.tbf_skipped.empty()) out["tbf_skipped"] = in.tbf_skipped;
  if (in.extra.is_object()) out.update(in.extra);
  return out;
}

}  // namespace fedec::bench_upload
