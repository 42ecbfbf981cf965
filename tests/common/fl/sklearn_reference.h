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

struct DbscanJob {
  std::vector<float> points;  // Row-major n x dim.
  int dim = 0;
  double eps = 0;
  int min_samples = 0;
};

// sklearn.cluster.DBSCAN(eps, min_samples).fit(points).labels_ for each job, in one
// python process (its start-up and sklearn import dominate); an empty vector for a job
// whose labels could not be read.
inline std::vector<std::vector<int32_t>> SklearnDbscan(const std::vector<DbscanJob>& jobs) {
  const std::string list = TempPath("jobs.txt");
  std::ofstream manifest(list);
  for (size_t i = 0; i < jobs.size(); ++i) {
    const std::string in = TempPath(fmt::format("points{}.f32", i));
    std::ofstream f(in, std::ios::binary);
    f.write(reinterpret_cast<const char*>(jobs[i].points.data()),
            static_cast<std::streamsize>(jobs[i].points.size() * sizeof(float)));
    manifest << fmt::format("{} {} {:.17g} {} {}.labels\n", in, jobs[i].dim, jobs[i].eps,
                            jobs[i].min_samples, in);
  }
  manifest.close();
  const std::string cmd = fmt::format(
      "/usr/bin/python3 -c \"import numpy as np; from sklearn.cluster import DBSCAN\n"
      "for line in open('{}'):\n"
      "  p, d, e, m, o = line.split()\n"
      "  x = np.fromfile(p, dtype=np.float32).reshape(-1, int(d))\n"
      "  DBSCAN(eps=float(e), min_samples=int(m)).fit(x).labels_.astype(np.int32).tofile(o)\"",
      list);
  const bool ran = std::system(cmd.c_str()) == 0;
  std::vector<std::vector<int32_t>> out(jobs.size());
  for (size_t i = 0; i < jobs.size(); ++i) {
    const std::string in = TempPath(fmt::format("points{}.f32", i));
    if (ran) {
      std::ifstream f(in + ".labels", std::ios::binary);
      std::vector<char> bytes((std::istreambuf_iterator<char>(f)), {});
      out[i].resize(bytes.size() / sizeof(int32_t));
      std::copy(bytes.begin(), bytes.end(), reinterpret_cast<char*>(out[i].data()));
    }
    std::remove(in.c_str());
    std::remove((in + ".labels").c_str());
  }
  std::remove(list.c_str());
  return out;
}

}  // namespace fedec::fl::testing

#endif  // FEDEC_TESTS_COMMON_FL_SKLEARN_REFERENCE_H_
