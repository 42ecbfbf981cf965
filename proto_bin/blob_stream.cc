#include "proto_bin/blob_stream.h"

#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <unordered_set>

#include "common/base/check.h"
#include "fmt/format.h"
#include "proto_bin/byte_io.h"

namespace fedec::proto {

constexpr size_t kInflateBufferBytes = 256 * 1024;

struct BlobStreamDecoder::Zlib {
  z_stream zs{};
  std::string out = std::string(kInflateBufferBytes, '\0');
  Zlib() { CHECK_EQ(inflateInit(&zs), Z_OK); }
  ~Zlib() { inflateEnd(&zs); }
};

BlobStreamDecoder::BlobStreamDecoder(uint64_t blob_bytes, TensorSink sink,
                                     BlobDecodeOptions options)
    : blob_bytes_(blob_bytes), sink_(std::move(sink)), options_(options) {
}

BlobStreamDecoder::~BlobStreamDecoder() = default;

Status BlobStreamDecoder::Fail(Status s) {
  if (error_.ok()) error_ = std::move(s);
  return error_;
}

Status BlobStreamDecoder::Feed(std::string_view bytes) {
  RETURN_IF_ERROR(error_);
  if (bytes.size() > blob_bytes_ - fed_) {
    return Fail(InvalidArgumentError(fmt::format(
        "blob: {} bytes fed past byte {} of a {}-byte blob", bytes.size(), fed_, blob_bytes_)));
  }
  fed_ += bytes.size();
  if (!header_) {
    const size_t take = std::min(bytes.size(), kBlobHeaderBytes - header_bytes_.size());
    header_bytes_.append(bytes.substr(0, take));
    bytes.remove_prefix(take);
    if (header_bytes_.size() < kBlobHeaderBytes) return OkStatus();
    StatusOr<BlobHeader> header = ParseBlobHeader(header_bytes_, blob_bytes_, options_);
    if (!header.ok()) return Fail(header.status());
    header_ = *header;
    if (header_->compressed) zlib_ = std::make_unique<Zlib>();
  }
  if (bytes.empty()) return OkStatus();
  Status s = header_->compressed ? Inflate(bytes) : TakeBody(bytes);
  return s.ok() ? s : Fail(s);
}

Status BlobStreamDecoder::Inflate(std::string_view stored) {
  if (zlib_done_) {
    return InvalidArgumentError("blob body: bytes after the end of the zlib stream");
  }
  z_stream& zs = zlib_->zs;
  while (!stored.empty()) {
    const size_t piece = std::min<size_t>(stored.size(), 1u << 30);
    zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(stored.data()));
    zs.avail_in = static_cast<uInt>(piece);
    stored.remove_prefix(piece);
    while (zs.avail_in > 0 && !zlib_done_) {
      zs.next_out = reinterpret_cast<Bytef*>(zlib_->out.data());
      zs.avail_out = static_cast<uInt>(zlib_->out.size());
      const int rc = inflate(&zs, Z_NO_FLUSH);
      if (rc != Z_OK && rc != Z_STREAM_END) {
        return InvalidArgumentError(fmt::format("blob body: corrupt zlib stream ({})",
                                                zs.msg ? zs.msg : "no message"));
      }
      const size_t produced = zlib_->out.size() - zs.avail_out;
      RETURN_IF_ERROR(TakeBody(std::string_view(zlib_->out.data(), produced)));
      zlib_done_ = rc == Z_STREAM_END;
    }
    if (zlib_done_ && (zs.avail_in > 0 || !stored.empty())) {
      return InvalidArgumentError("blob body: bytes after the end of the zlib stream");
    }
  }
  return OkStatus();
}

Status BlobStreamDecoder::TakeBody(std::string_view body) {
  if (body.size() > header_->raw_body_bytes - body_bytes_) {
    return InvalidArgumentError(fmt::format("blob body: inflates past its raw_body_len of {}",
                                            header_->raw_body_bytes));
  }
  body_bytes_ += body.size();
  sha_.Update(body);
  pending_.append(body);
  return ParseRecords();
}

Status BlobStreamDecoder::ParseRecords() {
  std::string_view rest = std::string_view(pending_).substr(pending_at_);
  if (!tensor_count_) {
    if (rest.size() < 4) return OkStatus();
    ByteReader r(rest);
    tensor_count_ = r.U32();
    if (*tensor_count_ > kMaxBlobTensors) {
      return InvalidArgumentError(
          fmt::format("blob body: {} tensors (at most {})", *tensor_count_, kMaxBlobTensors));
    }
    pending_at_ += 4;
    rest.remove_prefix(4);
  }
  while (tensors_done_ < *tensor_count_) {
    std::optional<uint64_t> length = BlobRecordLength(rest);
    // Once the whole body is in, an incomplete record is decoded, which says what is short.
    if (!length && body_bytes_ < header_->raw_body_bytes) break;
    const std::string_view record = rest.substr(0, length.value_or(rest.size()));
    BlobTensorInfo info;
    tensor::NamedTensor t;
    RETURN_IF_ERROR(
        DecodeBlobRecord(record, header_->version, tensors_done_, options_, &elements_, &info, &t));
    if (!names_.insert(info.name).second) {
      return InvalidArgumentError(
          fmt::format("blob body: tensor name '{}' appears twice", info.name));
    }
    RETURN_IF_ERROR(sink_(tensors_done_, info, std::move(t)));
    ++tensors_done_;
    pending_at_ += record.size();
    rest.remove_prefix(record.size());
  }
  if (tensors_done_ == *tensor_count_ && !rest.empty()) {
    return InvalidArgumentError(fmt::format("blob body: {} trailing bytes", rest.size()));
  }
  if (pending_at_ > 0 && pending_at_ * 2 >= pending_.size()) {
    pending_.erase(0, pending_at_);
    pending_at_ = 0;
  }
  return OkStatus();
}

Status BlobStreamDecoder::Finish() {
  RETURN_IF_ERROR(error_);
  if (fed_ != blob_bytes_ || !header_) {
    return Fail(InvalidArgumentError(
        fmt::format("blob: {} of its {} bytes arrived", fed_, blob_bytes_)));
  }
  if (header_->compressed && !zlib_done_) {
    return Fail(InvalidArgumentError("blob body: the zlib stream ends short"));
  }
  if (body_bytes_ != header_->raw_body_bytes) {
    return Fail(InvalidArgumentError(fmt::format("blob body: {} bytes, raw_body_len says {}",
                                                 body_bytes_, header_->raw_body_bytes)));
  }
  if (sha_.Finish() != header_->body_sha256) {
    return Fail(InvalidArgumentError("blob: body SHA-256 does not match the header (corrupt blob)"));
  }
  if (!tensor_count_) return Fail(InvalidArgumentError("blob body: no tensor count"));
  if (tensors_done_ != *tensor_count_) {
    return Fail(InvalidArgumentError(fmt::format("blob body: {} of {} tensors present",
                                                 tensors_done_, *tensor_count_)));
  }
  return OkStatus();
}

}  // namespace fedec::proto
