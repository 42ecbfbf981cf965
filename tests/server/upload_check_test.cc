// UploadCheck: an upload checked as its chunks arrive gets the verdict the commit-time
// path (decode, apply the delta, fl::ValidateUpdate) gives, for good and bad updates.
#include "server/upload_check.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "proto_bin/blob_format.h"
#include "proto_bin/update_codec.h"

namespace fedec::server {
namespace {

using tensor::ModelState;
using tensor::NamedTensor;

ModelState Layout(float fill) {
  ModelState m;
  m.tensors.push_back(NamedTensor{"conv.weight", {30, 50}, std::vector<float>(1500, fill), true});
  m.tensors.push_back(NamedTensor{"conv.bias", {30}, std::vector<float>(30, fill), true});
  return m;
}

struct Case {
  std::string name;
  std::string blob;
  bool with_base = true;
};

// The verdict of the check fed in 97-byte chunks, and that of the commit-time path.
std::pair<Status, Status> Verdicts(const Case& c, const ModelState& layout,
                                   const ModelState& base, const fl::UpdateLimits& limits) {
  auto shared_base = std::make_shared<const ModelState>(base);
  UploadCheck check(
      "robot-1", 2, c.blob.size(), &layout, limits,
      [&](int64_t) -> StatusOr<std::shared_ptr<const ModelState>> {
        if (!c.with_base) return InvalidArgumentError("update from robot-1: no base kept");
        return shared_base;
      },
      {});
  for (size_t at = 0; at < c.blob.size(); at += 97) {
    check.Feed(static_cast<int64_t>(at), std::string_view(c.blob).substr(at, 97));
  }
  EXPECT_TRUE(check.usable());
  Status streamed = check.Finish();
  StatusOr<proto::Blob> blob = proto::DecodeBlob(c.blob);
  Status whole = blob.status();
  if (whole.ok()) whole = layout.CheckSameLayout(blob->state);
  if (whole.ok() && blob->kind == proto::BlobKind::kUpdate) {
    if (!c.with_base) {
      whole = InvalidArgumentError("no base");
    } else {
      StatusOr<ModelState> model = proto::ApplyDelta(base, blob->state);
      whole = model.ok() ? fl::ValidateUpdate("robot-1", *model, 10, base, limits)
                         : model.status();
    }
  } else if (whole.ok()) {
    whole = fl::ValidateUpdate("robot-1", blob->state, 10, blob->state, limits);
  }
  return {streamed, whole};
}

TEST(UploadCheck, GivesTheCommitTimeVerdictForGoodAndBadUpdates) {
  const ModelState layout = Layout(0);
  const ModelState base = Layout(0.5f);
  fl::UpdateLimits limits;
  limits.max_l2_norm = 100;
  limits.max_delta_l2_norm = 5;
  ModelState small_step = Layout(0.01f);
  ModelState nan_step = small_step;
  nan_step.tensors[0].values[7] = std::numeric_limits<float>::quiet_NaN();
  ModelState big_step = Layout(0.2f);  // ||delta|| = 0.2 * sqrt(1530) = 7.8 > 5.
  ModelState huge_model = Layout(3.0f);  // ||model|| = 3 * sqrt(1530) = 117 > 100.
  ModelState renamed = small_step;
  renamed.tensors[1].name = "conv.b";
  ModelState reshaped = small_step;
  reshaped.tensors[0].shape = {50, 30};
  ModelState extra = small_step;
  extra.tensors.push_back(NamedTensor{"extra", {2}, {0, 0}, true});
  ModelState missing = small_step;
  missing.tensors.pop_back();
  proto::BlobEncodeOptions int8;
  int8.codec = proto::TensorCodec::kInt8;
  proto::BlobEncodeOptions sparse;
  sparse.codec = proto::TensorCodec::kSparseInt8;
  std::string corrupt = proto::EncodeBlob(small_step, proto::BlobKind::kUpdate, 1);
  corrupt[corrupt.size() / 2] ^= 0x10;
  const std::vector<Case> cases = {
      {"good fp32 delta", proto::EncodeBlob(small_step, proto::BlobKind::kUpdate, 1)},
      {"good int8 delta", proto::EncodeBlob(small_step, proto::BlobKind::kUpdate, 1, int8)},
      {"good sparse-int8 delta",
       proto::EncodeBlob(small_step, proto::BlobKind::kUpdate, 1, sparse)},
      {"good full model", proto::EncodeBlob(base, proto::BlobKind::kFull, 0)},
      {"NaN in the delta", proto::EncodeBlob(nan_step, proto::BlobKind::kUpdate, 1)},
      {"delta over its bound", proto::EncodeBlob(big_step, proto::BlobKind::kUpdate, 1)},
      {"full model over its bound", proto::EncodeBlob(huge_model, proto::BlobKind::kFull, 0)},
      {"renamed tensor", proto::EncodeBlob(renamed, proto::BlobKind::kUpdate, 1)},
      {"reshaped tensor", proto::EncodeBlob(reshaped, proto::BlobKind::kUpdate, 1)},
      {"one tensor too many", proto::EncodeBlob(extra, proto::BlobKind::kUpdate, 1)},
      {"one tensor short", proto::EncodeBlob(missing, proto::BlobKind::kUpdate, 1)},
      {"corrupt byte", corrupt},
      {"not a blob", std::string(300, 'x')},
      {"delta with no base kept", proto::EncodeBlob(small_step, proto::BlobKind::kUpdate, 1),
       false},
  };
  for (const Case& c : cases) {
    auto [streamed, whole] = Verdicts(c, layout, base, limits);
    EXPECT_EQ(streamed.ok(), whole.ok()) << c.name << ": " << streamed << " / " << whole;
    EXPECT_EQ(streamed.ok(), c.name.rfind("good", 0) == 0) << c.name << ": " << streamed;
    if (!streamed.ok()) {
      EXPECT_EQ(streamed.code(), StatusCode::kInvalidArgument) << c.name << ": " << streamed;
      EXPECT_NE(streamed.message().find("robot-1"), std::string::npos) << streamed;
    }
  }
}

TEST(UploadCheck, SkipsBytesItHasAndGivesUpOnAGap) {
  const ModelState layout = Layout(0);
  const std::string blob = proto::EncodeBlob(Layout(0.01f), proto::BlobKind::kFull, 0);
  auto no_base = [](int64_t) -> StatusOr<std::shared_ptr<const ModelState>> {
    return InvalidArgumentError("none");
  };
  UploadCheck resent("robot-1", 2, blob.size(), &layout, {}, no_base, {});
  resent.Feed(0, std::string_view(blob).substr(0, 100));
  resent.Feed(50, std::string_view(blob).substr(50, 100));  // Re-sent overlap.
  resent.Feed(150, std::string_view(blob).substr(150));
  ASSERT_TRUE(resent.usable());
  EXPECT_EQ(resent.fed_bytes(), static_cast<int64_t>(blob.size()));
  EXPECT_TRUE(resent.Finish().ok());

  UploadCheck gap("robot-1", 2, blob.size(), &layout, {}, no_base, {});
  gap.Feed(0, std::string_view(blob).substr(0, 100));
  gap.Feed(120, std::string_view(blob).substr(120));
  EXPECT_FALSE(gap.usable());
}

}  // namespace
}  // namespace fedec::server
