// UploadReport: the results of `fedec bench upload` as DESIGN.md §3 fixes them
// (`rate_mbps`, `transfers`: [{`what`, `model`, `codec`, `bytes`, `seconds`,
// `goodput_mbps`}], `ratio_raw_over_fedec`), with the figures this benchmark adds: wire
// bytes, the link's own goodput, CPU time spent preparing each payload, link idle time,
// the paper's Table II beside them, and which codec is "best" under the validation-loss
// budget.
//
// Definitions. bytes: the payload (a bag, an archive, or a weight blob plus the embedding
// floats of its UPLOAD_BEGIN). seconds: from connecting to the last ACK (or the server's
// refusal at commit), summed over the parts of a payload split to fit the server's blob
// cap. goodput_mbps = bytes * 8 / seconds / 1e6. link_goodput_mbps uses the time to the
// last chunk written instead; commit_s is the rest (the last chunk's ACK waits for the
// server to commit the upload). A raw payload may be sent as its first bytes only: then
// `bytes` is what was sent and measured, `whole_bytes` the payload's size, and
// `extrapolated_seconds` = seconds * whole_bytes / bytes (the whole at the measured
// goodput). The ratio is the raw rosbag's whole bytes over the bytes of the best Fed-EC payload of the paper-scale model: the
// smallest one whose codec costs at most max_val_loss_cost_pct of validation loss, among
// codecs whose cost is known.
//
// Thread-safety: plain values and pure functions.
#ifndef FEDEC_TOOLS_BENCH_UPLOAD_UPLOAD_REPORT_H_
#define FEDEC_TOOLS_BENCH_UPLOAD_UPLOAD_REPORT_H_

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "nlohmann/json.hpp"

namespace fedec::bench_upload {

struct TransferRecord {
  std::string what;   // "raw" | "fedec".
  std::string model;  // The preset; for raw data the dataset's form: "rosbag", "tar.gz".
  std::string codec;  // fp32 | fp16 | int8 | topk; raw: "none" (bag) or "gzip".
  std::string link = "loopback";  // "loopback" (app bucket) | "veth+tbf" | "veth+tbf+app".
  uint64_t bytes = 0;
  uint64_t wire_bytes = 0;  // Everything the session wrote: frames, tags, UPLOAD_BEGIN.
  int parts = 1;
  double seconds = 0;
  double sending_seconds = 0;  // To the last chunk written.
  double prepare_cpu_s = 0;    // CPU time serialising / compressing / encoding it.
  double link_wait_s = 0;      // Link idle waiting for this payload to be prepared.
  double window_stall_s = 0;   // Link idle waiting for ACKs with the window full.
  std::string verdict;         // "committed" or the server's refusal at commit.
  // Raw data sent as a prefix (--raw-upload-mbytes): the whole payload's size, whose time
  // is extrapolated at the prefix's measured goodput; 0 when the whole payload was sent.
  uint64_t whole_bytes = 0;
  uint64_t counted_bytes() const { return whole_bytes > 0 ? whole_bytes : bytes; }
};

// A record of `what` / `model` / `codec`, the measured fields zero.
TransferRecord NamedRecord(std::string what, std::string model, std::string codec);

struct PaperTableII {  // Fed-EC paper, Table II, at 12 Mbit/s.
  double rosbag_bytes = 1.8e9;
  double rosbag_seconds = 20 * 60 + 8;
  double weights_bytes = 78e6;
  double weights_seconds = 42;
  double ratio = 23;
};

struct ReportInputs {
  double rate_mbps = 12;
  std::string paper_scale_model = "wayfast";
  std::vector<TransferRecord> transfers;
  std::vector<TransferRecord> tbf_reference;  // Empty when skipped.
  std::string tbf_skipped;                    // Why, when skipped.
  // Validation-loss cost of each codec in percent, where known, and where it comes from.
  std::map<std::string, double> val_loss_cost_pct;
  std::string val_loss_cost_source;
  double max_val_loss_cost_pct = 2;
  double startup_s = 0;  // Link idle before its first byte (preparing the first payload).
  nlohmann::json extra;  // Merged into the top level (dataset, bag account, setup ...).
};

double GoodputMbps(uint64_t bytes, double seconds);
nlohmann::json TransferJson(const TransferRecord& t, double rate_mbps);

// The best Fed-EC transfer of `model` (see above), or nullopt when no codec qualifies.
std::optional<TransferRecord> BestFedecTransfer(const ReportInputs& in, const std::string& model);

nlohmann::json UploadReportJson(const ReportInputs& in);

}  // namespace fedec::bench_upload

#endif  // FEDEC_TOOLS_BENCH_UPLOAD_UPLOAD_REPORT_H_
