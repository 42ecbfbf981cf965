#include "tools/rosbag/bag_writer.h"

#include <cerrno>
#include <cmath>
#include <cstring>

#include "fmt/format.h"

namespace fedec::rosbag {
namespace {

constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr size_t kMagicBytes = sizeof(kMagic) - 1;
constexpr size_t kBagHeaderRecordBytes = 4096;

enum Op : uint8_t {
  kMsgData = 0x02,
  kBagHeader = 0x03,
  kIndexData = 0x04,
  kChunk = 0x05,
  kChunkInfo = 0x06,
  kConnection = 0x07,
};

template <typename T>
std::string Le(T value) {
  std::string out(sizeof(T), '\0');
  for (size_t i = 0; i < sizeof(T); ++i) {
    out[i] = static_cast<char>((static_cast<uint64_t>(value) >> (8 * i)) & 0xff);
  }
  return out;
}

std::string Field(std::string_view name, std::string_view value) {
  std::string out = Le<uint32_t>(static_cast<uint32_t>(name.size() + 1 + value.size()));
  out += name;
  out += '=';
  out += value;
  return out;
}

std::string Record(std::string_view header, std::string_view data) {
  std::string out = Le<uint32_t>(static_cast<uint32_t>(header.size()));
  out += header;
  out += Le<uint32_t>(static_cast<uint32_t>(data.size()));
  out += data;
  return out;
}

std::string OpField(Op op) { return Field("op", std::string(1, static_cast<char>(op))); }

std::string BagHeaderRecord(uint64_t index_pos, uint32_t conn_count, uint32_t chunk_count) {
  std::string header = OpField(kBagHeader) + Field("index_pos", Le<uint64_t>(index_pos)) +
                       Field("conn_count", Le<uint32_t>(conn_count)) +
                       Field("chunk_count", Le<uint32_t>(chunk_count));
  // The record is padded to a fixed size so that Close can rewrite it in place.
  size_t padding = kBagHeaderRecordBytes - 8 - header.size();
  return Record(header, std::string(padding, ' '));
}

}  // namespace

RosTime RosTime::FromSeconds(double seconds) {
  double whole = std::floor(seconds);
  RosTime t;
  t.sec = static_cast<uint32_t>(whole);
  t.nsec = static_cast<uint32_t>(std::llround((seconds - whole) * 1e9));
  if (t.nsec >= 1'000'000'000u) {
    t.sec += 1;
    t.nsec -= 1'000'000'000u;
  }
  return t;
}

StatusOr<std::unique_ptr<BagWriter>> BagWriter::Create(const std::string& path,
                                                       uint32_t chunk_bytes) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) return ErrnoToStatus(errno, "creating bag " + path);
  std::unique_ptr<BagWriter> writer(new BagWriter(file, path, chunk_bytes));
  RETURN_IF_ERROR(writer->Append(std::string_view(kMagic, kMagicBytes)));
  RETURN_IF_ERROR(writer->Append(BagHeaderRecord(0, 0, 0)));
  return writer;
}

BagWriter::BagWriter(std::FILE* file, std::string path, uint32_t chunk_bytes)
    : file_(file), path_(std::move(path)), chunk_bytes_(chunk_bytes) {}

BagWriter::~BagWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

Status BagWriter::Append(std::string_view bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    return ErrnoToStatus(errno, fmt::format("writing bag {} at byte {}", path_, position_));
  }
  position_ += bytes.size();
  return OkStatus();
}

std::string BagWriter::ConnectionRecord(const Connection& c) const {
  std::string header = OpField(kConnection) + Field("conn", Le<uint32_t>(c.id)) +
                       Field("topic", c.topic);
  std::string data = Field("topic", c.topic) + Field("type", c.type.name) +
                     Field("md5sum", c.type.md5sum) +
                     Field("message_definition", c.type.definition);
  return Record(header, data);
}

Status BagWriter::Write(const std::string& topic, const MessageType& type, RosTime time,
                        std::string_view serialized) {
  if (closed_) return FailedPreconditionError("writing to closed bag " + path_);
  auto it = connections_.find(topic);
  if (it == connections_.end()) {
    Connection c{static_cast<uint32_t>(connections_.size()), topic, type};
    it = connections_.emplace(topic, std::move(c)).first;
    chunk_ += ConnectionRecord(it->second);
  } else if (it->second.type.name != type.name) {
    return InvalidArgumentError(fmt::format("bag {}: topic {} carries {}, not {}", path_,
                                            topic, it->second.type.name, type.name));
  }
  const Connection& c = it->second;
  chunk_index_[c.id].push_back({time.Packed(), static_cast<uint32_t>(chunk_.size())});
  std::string header = OpField(kMsgData) + Field("conn", Le<uint32_t>(c.id)) +
                       Field("time", Le<uint64_t>(time.Packed()));
  chunk_ += Record(header, serialized);
  uint64_t t = static_cast<uint64_t>(time.sec) * 1'000'000'000ull + time.nsec;
  chunk_start_ = std::min(chunk_start_, t);
  chunk_end_ = std::max(chunk_end_, t);
  ++messages_;
  if (chunk_.size() >= chunk_bytes_) return FlushChunk();
  return OkStatus();
}

Status BagWriter::FlushChunk() {
  if (chunk_.empty()) return OkStatus();
  const uint64_t chunk_pos = position_;
  std::string header = OpField(kChunk) + Field("compression", "none") +
                       Field("size", Le<uint32_t>(static_cast<uint32_t>(chunk_.size())));
  RETURN_IF_ERROR(Append(Record(header, chunk_)));
  std::string info_data;
  for (const auto& [conn, entries] : chunk_index_) {
    std::string data;
    for (const IndexEntry& e : entries) data += Le<uint64_t>(e.time) + Le<uint32_t>(e.offset);
    std::string index_header = OpField(kIndexData) + Field("ver", Le<uint32_t>(1)) +
                               Field("conn", Le<uint32_t>(conn)) +
                               Field("count", Le<uint32_t>(entries.size()));
    RETURN_IF_ERROR(Append(Record(index_header, data)));
    info_data += Le<uint32_t>(conn) + Le<uint32_t>(entries.size());
  }
  auto packed = [](uint64_t ns) {
    return RosTime{static_cast<uint32_t>(ns / 1'000'000'000ull),
                   static_cast<uint32_t>(ns % 1'000'000'000ull)}
        .Packed();
  };
  std::string info_header =
      OpField(kChunkInfo) + Field("ver", Le<uint32_t>(1)) +
      Field("chunk_pos", Le<uint64_t>(chunk_pos)) +
      Field("start_time", Le<uint64_t>(packed(chunk_start_))) +
      Field("end_time", Le<uint64_t>(packed(chunk_end_))) +
      Field("count", Le<uint32_t>(chunk_index_.size()));
  chunk_infos_.push_back(Record(info_header, info_data));
  chunk_.clear();
  chunk_index_.clear();
  chunk_start_ = UINT64_MAX;
  chunk_end_ = 0;
  return OkStatus();
}

Status BagWriter::Close() {
  if (closed_) return OkStatus();
  RETURN_IF_ERROR(FlushChunk());
  const uint64_t index_pos = position_;
  std::vector<const Connection*> by_id(connections_.size());
  for (const auto& [topic, c] : connections_) by_id[c.id] = &c;
  for (const Connection* c : by_id) RETURN_IF_ERROR(Append(ConnectionRecord(*c)));
  for (const std::string& info : chunk_infos_) RETURN_IF_ERROR(Append(info));
  if (std::fseek(file_, static_cast<long>(kMagicBytes), SEEK_SET) != 0 ||
      std::fwrite(BagHeaderRecord(index_pos, static_cast<uint32_t>(connections_.size()),
                                  static_cast<uint32_t>(chunk_infos_.size()))
                      .data(),
                  1, kBagHeaderRecordBytes, file_) != kBagHeaderRecordBytes ||
      std::fflush(file_) != 0) {
    return ErrnoToStatus(errno, "finishing bag " + path_);
  }
  closed_ = true;
  if (std::fclose(file_) != 0) {
    file_ = nullptr;
    return ErrnoToStatus(errno, "closing bag " + path_);
  }
  file_ = nullptr;
  return OkStatus();
}

}  // namespace fedec::rosbag
