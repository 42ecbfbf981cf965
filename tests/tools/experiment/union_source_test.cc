#include "tools/experiment/union_source.h"

#include "gtest/gtest.h"

namespace fedec::experiment {
namespace {

// Samples whose colour image is 1x1 with the value `first + index`.
class CountingSource final : public data::SampleSource {
 public:
  CountingSource(size_t n, int first) : n_(n), first_(first) {}
  size_t size() const override { return n_; }
  StatusOr<data::Sample> Get(size_t index) const override {
    data::Sample s;
    s.color = cv::Mat(1, 1, CV_8UC3, cv::Scalar(first_ + static_cast<int>(index), 0, 0));
    return s;
  }

 private:
  size_t n_;
  int first_;
};

int ValueOf(const data::Sample& s) { return s.color.at<cv::Vec3b>(0, 0)[0]; }

TEST(UnionSource, HoldsEveryPartBackToBackSkippingEmptyParts) {
  CountingSource a(3, 10), empty(0, 0), b(2, 50);
  UnionSource all({&a, &empty, &b});
  ASSERT_EQ(all.size(), 5u);
  const int expected[] = {10, 11, 12, 50, 51};
  for (size_t i = 0; i < all.size(); ++i) {
    StatusOr<data::Sample> s = all.Get(i);
    ASSERT_TRUE(s.ok());
    EXPECT_EQ(ValueOf(*s), expected[i]) << "index " << i;
  }
}

}  // namespace
}  // namespace fedec::experiment
