// UploadReportJson: the DESIGN.md §3 fields, goodput, and the ratio against the best codec
// under the validation-loss budget.
#include "tools/bench_upload/upload_report.h"

#include "gtest/gtest.h"

namespace fedec::bench_upload {
namespace {

TransferRecord Transfer(const std::string& what, const std::string& model, const std::string& codec,
                        uint64_t bytes, double seconds) {
  TransferRecord t;
  t.what = what;
  t.model = model;
  t.codec = codec;
  t.bytes = bytes;
  t.seconds = seconds;
  return t;
}

ReportInputs Inputs() {
  ReportInputs in;
  in.rate_mbps = 12;
  in.transfers = {Transfer("raw", "rosbag", "none", 150'000'000, 100),
                  Transfer("raw", "tar.gz", "gzip", 60'000'000, 40),
                  Transfer("fedec", "wayfast", "fp32", 75'000'000, 50),
                  Transfer("fedec", "wayfast", "int8", 15'000'000, 10),
                  Transfer("fedec", "wayfast", "topk", 600'000, 0.5),
                  Transfer("fedec", "wayfast-lite", "topk", 60'000, 0.1)};
  in.val_loss_cost_pct = {{"fp32", 0}, {"int8", 0.4}, {"topk", 1.5}};
  return in;
}

TEST(UploadReport, HasTheDesignFieldsAndGoodputOfEachTransfer) {
  const nlohmann::json j = UploadReportJson(Inputs());
  EXPECT_EQ(j["rate_mbps"], 12.0);
  ASSERT_EQ(j["transfers"].size(), 6u);
  const nlohmann::json& raw = j["transfers"][0];
  EXPECT_EQ(raw["what"], "raw");
  EXPECT_EQ(raw["model"], "rosbag");
  EXPECT_EQ(raw["codec"], "none");
  EXPECT_EQ(raw["bytes"], 150'000'000u);
  EXPECT_DOUBLE_EQ(raw["seconds"].get<double>(), 100);
  EXPECT_DOUBLE_EQ(raw["goodput_mbps"].get<double>(), 12.0);
  EXPECT_NEAR(j["transfers"][4]["goodput_mbps"].get<double>(), 9.6, 1e-9);
  EXPECT_NEAR(j["transfers"][4]["goodput_error_pct"].get<double>(), -20, 1e-9);
}

TEST(UploadReport, RatioIsRawRosbagOverTheSmallestCodecWithinTheLossBudget) {
  const nlohmann::json j = UploadReportJson(Inputs());
  EXPECT_EQ(j["best_codec"], "topk");
  EXPECT_DOUBLE_EQ(j["ratio_raw_over_fedec"].get<double>(), 250.0);
  EXPECT_DOUBLE_EQ(j["ratio_raw_over_each"]["wayfast/int8"].get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(j["paper"]["ratio_raw_over_fedec"].get<double>(), 23);
  EXPECT_DOUBLE_EQ(j["paper_rosbag_over_best"].get<double>(), 3000.0);
}

// A raw payload sent as its first bytes: its time is extrapolated at the measured goodput
// and the ratio counts the whole payload.
TEST(UploadReport, RawPrefixIsExtrapolatedAndTheRatioCountsTheWhole) {
  ReportInputs in = Inputs();
  in.transfers[0].bytes = 15'000'000;  // The first 15 MB of a 1.8 GB bag, in 10 s.
  in.transfers[0].seconds = 10;
  in.transfers[0].whole_bytes = 1'800'000'000;
  const nlohmann::json j = UploadReportJson(in);
  EXPECT_DOUBLE_EQ(j["transfers"][0]["extrapolated_seconds"].get<double>(), 1200);
  EXPECT_EQ(j["transfers"][0]["whole_bytes"], 1'800'000'000u);
  EXPECT_TRUE(j["transfers"][1]["extrapolated_seconds"].is_null());
  EXPECT_EQ(j["transfers"][1]["whole_bytes"], 60'000'000u);
  EXPECT_DOUBLE_EQ(j["ratio_raw_over_fedec"].get<double>(), 3000.0);
}

TEST(UploadReport, CodecOverTheLossBudgetOrOfUnknownCostIsNotBest) {
  ReportInputs in = Inputs();
  in.val_loss_cost_pct["topk"] = 2.5;  // Over the 2 % budget.
  EXPECT_EQ(UploadReportJson(in)["best_codec"], "int8");
  in.val_loss_cost_pct.erase("topk");  // Unknown.
  in.val_loss_cost_pct.erase("int8");
  EXPECT_EQ(UploadReportJson(in)["best_codec"], "fp32");
  in.val_loss_cost_pct.clear();
  const nlohmann::json j = UploadReportJson(in);
  EXPECT_TRUE(j["best_codec"].is_null());
  EXPECT_TRUE(j["ratio_raw_over_fedec"].is_null());
}

TEST(UploadReport, LinkIdleAddsStartupWaitsAndWindowStalls) {
  ReportInputs in = Inputs();
  in.startup_s = 2;
  in.transfers[1].link_wait_s = 0.5;
  in.transfers[2].window_stall_s = 0.25;
  in.transfers[2].prepare_cpu_s = 3;
  const nlohmann::json j = UploadReportJson(in);
  EXPECT_DOUBLE_EQ(j["cpu"]["link_idle_s"].get<double>(), 2.75);
  EXPECT_DOUBLE_EQ(j["cpu"]["prepare_cpu_s"].get<double>(), 3);
}

}  // namespace
}  // namespace fedec::bench_upload
