// make_cross_arch_golden --out DIR: writes this build's golden set (golden_cases.h) into
// DIR, one <case>.bin per case and a <case>.decoded.f32 per blob case. Run it once per
// architecture; deploy/cross-arm64.sh golden does both (x86_64 natively, aarch64 under
// qemu-user) into tests/data/cross_arch/<arch>/.
#include <cstdio>
#include <cstring>
#include <string>

#include "common/base/files.h"
#include "proto_bin/blob_format.h"
#include "tests/cross_arch/golden_cases.h"

namespace {

int Usage(const char* why) {
  std::fprintf(stderr,
               "%s\nusage: make_cross_arch_golden --out DIR\n"
               "  Writes the cross-architecture golden set of this build (%s) into DIR:\n"
               "  <case>.bin for every case, <case>.decoded.f32 for every blob case.\n",
               why, fedec::cross_arch::ArchName());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    Usage("make_cross_arch_golden: write a cross-architecture golden set");
    return 0;
  }
  if (argc != 3 || std::strcmp(argv[1], "--out") != 0) return Usage("want --out DIR");
  const std::string dir = argv[2];
  if (fedec::Status s = fedec::base::MakeDirectories(dir); !s.ok()) {
    std::fprintf(stderr, "%s\n", s.ToString().c_str());
    return 1;
  }
  for (const auto& c : fedec::cross_arch::MakeGoldenCases()) {
    fedec::Status s = fedec::base::WriteFileAtomically(dir + "/" + c.name + ".bin", c.bytes);
    if (s.ok() && c.kind == fedec::cross_arch::CaseKind::kBlob) {
      auto blob = fedec::proto::DecodeBlob(c.bytes);
      if (!blob.ok()) {
        std::fprintf(stderr, "case %s: %s\n", c.name.c_str(), blob.status().ToString().c_str());
        return 1;
      }
      s = fedec::base::WriteFileAtomically(dir + "/" + c.name + ".decoded.f32",
                                     fedec::cross_arch::ValuesAsBytes(blob->state));
    }
    if (!s.ok()) {
      std::fprintf(stderr, "case %s: %s\n", c.name.c_str(), s.ToString().c_str());
      return 1;
    }
    std::printf("%s/%s.bin  %zu bytes\n", dir.c_str(), c.name.c_str(), c.bytes.size());
  }
  return 0;
}
