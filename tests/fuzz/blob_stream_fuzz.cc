// libFuzzer target: BlobStreamDecoder against DecodeBlob (a differential target).
//
// The stream decoder promises to accept exactly the blobs DecodeBlob accepts and to hand
// out the same tensors (blob_stream.h). The target decodes one blob both ways, the stream
// fed in pieces whose sizes the input chooses, and aborts when the verdicts differ, when an
// accepted blob's tensors differ, or when a sink call comes out of order.
//
// Input: tests/fuzz/fuzz_blob.h's format, so that the blob_decoder corpus seeds this one;
// mode bits 2-7 seed the sizes of the pieces the stream is fed (1 B to 4 KiB, from a small
// LCG, so that header, record and zlib boundaries fall anywhere).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "proto_bin/blob_format.h"
#include "proto_bin/blob_stream.h"
#include "tests/fuzz/fuzz_blob.h"
#include "tests/fuzz/fuzz_input.h"

namespace {

using namespace fedec::proto;

// Bit for bit: the blob may carry NaNs (finiteness is the validator's business, not the
// decoder's), and NaN != NaN.
bool SameBits(const std::vector<fedec::tensor::NamedTensor>& a,
              const std::vector<fedec::tensor::NamedTensor>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].name != b[i].name || a[i].shape != b[i].shape ||
        a[i].is_parameter != b[i].is_parameter || a[i].values.size() != b[i].values.size() ||
        (!a[i].values.empty() && std::memcmp(a[i].values.data(), b[i].values.data(),
                                             a[i].values.size() * sizeof(float)) != 0)) {
      return false;
    }
  }
  return true;
}

[[noreturn]] void Disagree(const char* what, const fedec::Status& whole,
                           const fedec::Status& stream) {
  std::fprintf(stderr, "blob_stream_fuzz: %s\n  DecodeBlob: %s\n  stream: %s\n", what,
               whole.ToString().c_str(), stream.ToString().c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fedec::fuzz::FuzzInput input(data, size);
  const auto [mode, blob] = fedec::fuzz::ReadFuzzBlob(input);
  const BlobDecodeOptions options = fedec::fuzz::FuzzBlobOptions();
  auto whole = DecodeBlob(blob, options);

  std::vector<fedec::tensor::NamedTensor> streamed;
  auto sink = [&](size_t index, const BlobTensorInfo&, fedec::tensor::NamedTensor tensor) {
    if (index != streamed.size()) {
      std::fprintf(stderr, "blob_stream_fuzz: tensor %zu handed out as %zu\n", streamed.size(),
                   index);
      std::abort();
    }
    streamed.push_back(std::move(tensor));
    return fedec::OkStatus();
  };
  BlobStreamDecoder stream(blob.size(), sink, options);
  uint32_t lcg = 0x9e3779b9u ^ (mode >> 2);
  fedec::Status status;
  for (size_t at = 0; at < blob.size() && status.ok();) {
    lcg = lcg * 1664525u + 1013904223u;
    const size_t piece = std::min<size_t>(1 + (lcg >> 20), blob.size() - at);
    status = stream.Feed(std::string_view(blob).substr(at, piece));
    at += piece;
  }
  if (status.ok()) status = stream.Finish();

  const fedec::Status whole_status = whole.ok() ? fedec::OkStatus() : whole.status();
  if (whole.ok() != status.ok()) Disagree("verdicts differ", whole_status, status);
  if (whole.ok() && !SameBits(streamed, whole->state.tensors)) {
    Disagree("accepted blob decoded to different tensors", whole_status, status);
  }
  return 0;
}
