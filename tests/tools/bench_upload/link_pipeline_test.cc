// The pipelined uplink against a real in-process fedec-server: a payload split in parts
// and refused at commit, a model committed, makers run in order, a failing maker.
//
// One test only: a BenchServer stops every daemon of the process when destroyed.
#include "tools/bench_upload/link_pipeline.h"

#include <random>

#include "common/models/presets.h"
#include "gtest/gtest.h"
#include "proto_bin/blob_format.h"

namespace fedec::bench_upload {
namespace {

Payload Raw(const BenchServer* server, size_t bytes, std::vector<std::string> robots) {
  Payload p;
  p.record.what = "raw";
  p.record.model = "rosbag";
  p.record.codec = "none";
  std::mt19937 rng(7);  // Incompressible, so that the session's frame zlib keeps it as is.
  for (size_t i = 0; i < bytes; ++i) p.bytes.push_back(static_cast<char>(rng()));
  p.server = server;
  p.robots = std::move(robots);
  p.embedding = {0.5f, 0.5f, 0.5f, 0.5f};
  p.refused_at_commit = true;
  return p;
}

TEST(LinkPipeline, UploadsPartsModelsAndPayloadsInOrderThroughTheRealServer) {
  BenchServerOptions options;
  options.config.model = "badgr-lite";
  options.config.embedding_dim = 4;
  options.config.expected_robots = 3;
  options.config.min_robots = 3;
  options.robots = {"raw-1", "raw-2", "raw-3", "model-1", "raw-4"};
  StatusOr<std::unique_ptr<BenchServer>> server = BenchServer::Start(options);
  ASSERT_TRUE(server.ok()) << server.status();
  LinkOptions link;
  link.rate_mbps = 0;  // Unthrottled: no test waits on a clock.
  link.chunk_bytes = 4096;
  link.window_chunks = 2;
  link.part_bytes = 10000;

  // Raw bytes in three parts, each stored whole and refused when committed.
  Payload raw = Raw(server->get(), 25000, {"raw-1", "raw-2", "raw-3"});
  StatusOr<TransferRecord> t = UploadPayload(raw, link);
  ASSERT_TRUE(t.ok()) << t.status();
  EXPECT_EQ(t->parts, 3);
  EXPECT_EQ(t->bytes, 25000u + 16);
  EXPECT_GT(t->wire_bytes, 25000u);
  EXPECT_EQ(t->verdict.rfind("refused at commit", 0), 0u) << t->verdict;

  // Too few robots for the parts is an error before anything is sent.
  Payload short_of_robots = Raw(server->get(), 25000, {"raw-1"});
  EXPECT_EQ(PlanParts(&short_of_robots, link).code(), StatusCode::kInvalidArgument);

  // The pipeline: a model the server commits, then more raw bytes, in order.
  std::vector<PayloadMaker> makers;
  makers.push_back([&]() -> StatusOr<Payload> {
    ASSIGN_OR_RETURN(std::unique_ptr<models::Model> m, models::MakeModel("badgr-lite", 1));
    Payload p = Raw(server->get(), 0, {"model-1"});
    p.record = NamedRecord("fedec", "badgr-lite", "fp32");
    p.bytes = proto::EncodeBlob(m->ToModelState(), proto::BlobKind::kFull, 0);
    p.refused_at_commit = false;
    return p;
  });
  makers.push_back([&]() -> StatusOr<Payload> { return Raw(server->get(), 5000, {"raw-4"}); });
  std::vector<std::string> done;
  link.part_bytes = 128 << 20;
  StatusOr<PipelineResult> r = RunPipeline(makers, link, [&](const TransferRecord& rec) {
    done.push_back(rec.model + ":" + rec.verdict.substr(0, 9));
  });
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(done, (std::vector<std::string>{"badgr-lite:committed", "rosbag:refused a"}));
  EXPECT_GT(r->transfers[0].prepare_cpu_s, 0);

  // A maker that fails stops the pipeline with its error.
  makers = {[]() -> StatusOr<Payload> { return NotFoundError("no dataset"); }};
  EXPECT_EQ(RunPipeline(makers, link, nullptr).status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace fedec::bench_upload
