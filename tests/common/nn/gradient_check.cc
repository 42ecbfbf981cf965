#include "tests/common/nn/gradient_check.h"

#include <algorithm>
#include <cmath>

#include "common/nn/random.h"
#include "gtest/gtest.h"

namespace fedec::nn::testing {

Tensor RandomTensor(const Shape& shape, uint64_t seed, float scale) {
  Tensor t(shape);
  for (int64_t i = 0; i < t.size(); ++i) t[i] = HashUniform(seed, static_cast<uint64_t>(i)) * scale;
  return t;
}

namespace {
double Dot(const Tensor& a, const Tensor& b) {
  double s = 0.0;
  for (int64_t i = 0; i < a.size(); ++i) s += static_cast<double>(a[i]) * b[i];
  return s;
}
}  // namespace

int CheckGradients(const std::function<const Tensor&()>& forward,
                   const std::function<void(const Tensor&)>& backward,
                   const std::vector<GradTarget>& targets, const GradCheckOptions& options) {
  const Tensor& y0 = forward();
  const Tensor r = RandomTensor(y0.shape(), 777);
  backward(r);
  std::vector<Tensor> analytic;
  for (const GradTarget& t : targets) analytic.push_back(t.analytic_grad());
  int failures = 0;
  for (size_t k = 0; k < targets.size(); ++k) {
    Tensor& v = *targets[k].value;
    EXPECT_EQ(analytic[k].size(), v.size()) << targets[k].name;
    if (analytic[k].size() != v.size()) return ++failures;
    const int64_t n = v.size();
    const int64_t checks = std::min<int64_t>(n, options.max_checks);
    for (int64_t c = 0; c < checks; ++c) {
      const int64_t i = checks == n ? c : (c * 7919 + 13) % n;
      const float saved = v[i];
      v[i] = saved + options.eps;
      const double plus = Dot(r, forward());
      v[i] = saved - options.eps;
      const double minus = Dot(r, forward());
      v[i] = saved;
      const double num = (plus - minus) / (2.0 * options.eps);
      const double ana = analytic[k][i];
      const double scale = std::max({1.0, std::fabs(num), std::fabs(ana)});
      if (std::fabs(num - ana) / scale > options.tolerance) {
        ++failures;
        ADD_FAILURE() << targets[k].name << "[" << i << "]: numerical " << num
                      << " vs analytic " << ana;
      }
    }
  }
  forward();  // Leave the layer's state as for the unperturbed values.
  return failures;
}

}  // namespace fedec::nn::testing
