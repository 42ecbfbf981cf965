// Test helper: runs scikit-learn (/usr/bin/python3) on points the test wrote, so that
// fedec's DBSCAN and metrics are checked against the reference on many cases. When
// python3 or sklearn is missing, Available() is false and tests GTEST_SKIP.
#ifndef FEDEC_TESTS_COMMON_FL_SKLEARN_REFERENCE_H_
#define FEDEC_TESTS_COMMON_FL_SKLEARN_REFERENCE_H_

#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fmt/format.h"

namespace fedec::fl::testing {

inline bool SklearnAvailable() {
  static const bool available =
      std::system("/usr/bin/python3 -c 'import sklearn' >/dev/null 2>&1") == 0;
  return available;
}

inline std::string TempPath(const std::string& name) {
  const char* dir = std::getenv("TMPDIR");
  return fmt::format("{}/fedec_fl_{}_{}", dir ? dir : "/tmp", ::getpid(), name);
}

// sklearn.cluster.DBSCAN(eps, min_samples).fit(points).labels_ for a row-major n x dim
// float32 matrix; empty on failure.
inline std::vector<int32_t> SklearnDbscan(const std::vector<float>& points, int dim,
                                          double eps, int min_samples) {
  const std::string in = TempPath("points.f32");
  const std::string out = TempPath("labels.i32");
  {
    std::ofstream f(in, std::ios::binary);
    f.write(reinterpret_cast<const char*>(points.data()),
            static_cast<std::streamsize>(points.size() * sizeof(float)));
  }
  const std::string cmd = fmt::format(
      "/usr/bin/python3 -c \"import numpy as np; from sklearn.cluster import DBSCAN; "
      "x = np.fromfile('{}', dtype=np.float32).reshape(-1, {}); "
      "DBSCAN(eps={:.17g}, min_samples={}).fit(x).labels_.astype(np.int32).tofile('{}')\"",
      in, dim, eps, min_samples, out);
  std::vector<int32_t> labels;
  if (std::system(cmd.c_str()) == 0) {
    std::ifstream f(out, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(f)), {});
    labels.resize(bytes.size() / sizeof(int32_t));
    std::copy(bytes.begin(), bytes.end(), reinterpret_cast<char*>(labels.data()));
  }
  std::remove(in.c_str());
  std::remove(out.c_str());
  return labels;
}

}  // namespace fedec::fl::testing

#endif  // FEDEC_TESTS_COMMON_FL_SKLEARN_REFERENCE_H_
