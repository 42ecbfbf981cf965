#include "tools/bench_upload/codec_costs.h"

#include "gtest/gtest.h"

namespace fedec::bench_upload {
namespace {

TEST(CodecCosts, CostIsTheLossOverFp32MinusOneInPercent) {
  nlohmann::json j = {{"model", "badgr-lite"}, {"rounds", 10}, {"local_epochs", 2},
                      {"provenance", {{"commit", "abc123"}}},
                      {"codecs", {{{"codec", "fp32"}, {"final_avg_val_loss", 0.5}},
                                  {{"codec", "int8"}, {"final_avg_val_loss", 0.505}},
                                  {{"codec", "topk"}, {"final_avg_val_loss", 0.49}}}}};
  auto c = CodecCostsFromExperiment(j, "x.json");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_NEAR(c->cost_pct.at("fp32"), 0.0, 1e-12);
  EXPECT_NEAR(c->cost_pct.at("int8"), 1.0, 1e-9);
  EXPECT_NEAR(c->cost_pct.at("topk"), -2.0, 1e-9);
  EXPECT_NE(c->source.find("x.json"), std::string::npos);
  EXPECT_NE(c->source.find("abc123"), std::string::npos);
  EXPECT_NE(c->source.find("10 rounds, E = 2"), std::string::npos);
}

TEST(CodecCosts, ErrorsNameTheFileAndWhatIsMissing) {
  auto none = CodecCostsFromExperiment(nlohmann::json::object(), "a.json");
  EXPECT_NE(none.status().message().find("a.json: no codec sweep"), std::string::npos);
  nlohmann::json j = {{"codecs", {{{"codec", "int8"}, {"final_avg_val_loss", 0.5}}}}};
  EXPECT_NE(CodecCostsFromExperiment(j, "b.json").status().message().find("no fp32"),
            std::string::npos);
}

}  // namespace
}  // namespace fedec::bench_upload
