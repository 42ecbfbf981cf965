#include "proto_bin/frame_decoder.h"

#include <algorithm>
#include <utility>

#include "common/base/check.h"

namespace fedec::proto {
namespace {

// The payload buffer grows by at most this much ahead of the bytes that arrived.
constexpr size_t kInitialReserveBytes = 64 * 1024;

}  // namespace

size_t FrameDecoder::Feed(std::string_view bytes) {
  size_t used = 0;
  while (used < bytes.size() && !frame_ && state_ != State::kFailed) {
    std::string_view rest = bytes.substr(used);
    if (state_ == State::kHeader) {
      size_t take = std::min(rest.size(), kFrameHeaderBytes - header_.size());
      header_.append(rest.substr(0, take));
      used += take;
      if (header_.size() < kFrameHeaderBytes) continue;
      error_ = CheckFrameHeader(header_, authenticated_);
      if (!error_.ok()) {
        state_ = State::kFailed;
        break;
      }
      parsed_ = ParseFrameHeaderFields(header_);
      payload_.clear();
      payload_.reserve(std::min<size_t>(parsed_.payload_len, kInitialReserveBytes));
      state_ = State::kPayload;
    } else {
      size_t take = std::min<size_t>(rest.size(), parsed_.payload_len - payload_.size());
      payload_.append(rest.substr(0, take));
      used += take;
    }
    if (state_ == State::kPayload && payload_.size() == parsed_.payload_len) {
      frame_ = Frame{parsed_, std::move(header_), std::move(payload_)};
      header_.clear();
      payload_.clear();
      state_ = State::kHeader;
    }
  }
  return used;
}

Frame FrameDecoder::TakeFrame() {
  CHECK(frame_.has_value());
  Frame out = std::move(*frame_);
  frame_.reset();
  return out;
}

bool FrameDecoder::mid_frame() const {
  return state_ == State::kPayload || (state_ == State::kHeader && !header_.empty());
}

}  // namespace fedec::proto
