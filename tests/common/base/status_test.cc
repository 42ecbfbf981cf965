#include "common/base/status.h"

#include <cerrno>

#include "gtest/gtest.h"

namespace fedec {
namespace {

TEST(Status, DefaultIsOkWithEmptyMessage) {
  Status s;
  EXPECT_TRUE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kOk);
  EXPECT_EQ(s.message(), "");
  EXPECT_EQ(s.ToString(), "OK");
}

TEST(Status, OkCodeDropsTheMessage) {
  Status s(StatusCode::kOk, "ignored");
  EXPECT_TRUE(s.ok());
  EXPECT_EQ(s.message(), "");
}

TEST(Status, ErrorCarriesCodeAndMessage) {
  Status s = InvalidArgumentError("min_pts = 0 is out of range");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.ToString(), "INVALID_ARGUMENT: min_pts = 0 is out of range");
}

TEST(Status, ConstructorsUseAbseilCodeNames) {
  EXPECT_EQ(StatusCodeName(UnavailableError("x").code()), "UNAVAILABLE");
  EXPECT_EQ(StatusCodeName(DataLossError("x").code()), "DATA_LOSS");
  EXPECT_EQ(StatusCodeName(FailedPreconditionError("x").code()), "FAILED_PRECONDITION");
  EXPECT_EQ(StatusCodeName(UnauthenticatedError("x").code()), "UNAUTHENTICATED");
  EXPECT_EQ(StatusCodeName(ResourceExhaustedError("x").code()), "RESOURCE_EXHAUSTED");
  EXPECT_EQ(StatusCodeName(DeadlineExceededError("x").code()), "DEADLINE_EXCEEDED");
}

TEST(Status, CopiesAreIndependentAndEqual) {
  Status a = NotFoundError("robot r7");
  Status b = a;
  EXPECT_EQ(a, b);
  b = OkStatus();
  EXPECT_FALSE(a.ok());
  EXPECT_TRUE(b.ok());
  EXPECT_EQ(a.message(), "robot r7");
}

TEST(Status, WithContextPrefixesTheMessageAndKeepsTheCode) {
  Status s = NotFoundError("no such file").WithContext("loading /etc/x.toml");
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_EQ(s.message(), "loading /etc/x.toml: no such file");
  EXPECT_TRUE(OkStatus().WithContext("anything").ok());
}

TEST(Status, ErrnoMapsToCanonicalCodes) {
  EXPECT_EQ(ErrnoToStatus(ENOENT, "open a").code(), StatusCode::kNotFound);
  EXPECT_EQ(ErrnoToStatus(ENOSPC, "write a").code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(ErrnoToStatus(EIO, "fsync a").code(), StatusCode::kDataLoss);
  EXPECT_EQ(ErrnoToStatus(ECONNREFUSED, "connect").code(), StatusCode::kUnavailable);
  EXPECT_EQ(ErrnoToStatus(ETIMEDOUT, "read").code(), StatusCode::kDeadlineExceeded);
  EXPECT_EQ(ErrnoToStatus(EACCES, "open").code(), StatusCode::kPermissionDenied);
  Status s = ErrnoToStatus(ENOENT, "opening /nope");
  EXPECT_EQ(s.message(), "opening /nope: No such file or directory");
}

Status FailsWhen(bool fail) {
  RETURN_IF_ERROR(fail ? AbortedError("stop") : OkStatus());
  return InternalError("reached the end");
}

TEST(Status, ReturnIfErrorReturnsEarlyOnlyOnError) {
  EXPECT_EQ(FailsWhen(true).code(), StatusCode::kAborted);
  EXPECT_EQ(FailsWhen(false).code(), StatusCode::kInternal);
}

}  // namespace
}  // namespace fedec
