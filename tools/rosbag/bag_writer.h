// BagWriter: writes ROS 1 bag files (format 2.0, uncompressed chunks), the container a
// robot's raw sensor log travels in when it is uploaded for central learning. fedec
// writes them to count, byte for byte, what central learning would send (the paper's
// Table II: 1.8 GB of rosbag against 78 MB of weights), so the format is the real one and
// `rosbag info` / `rosbags` read the files.
//
// Layout (http://wiki.ros.org/Bags/Format/2.0), all integers little-endian:
//   "#ROSBAG V2.0\n"
//   record := header_len:u32 header data_len:u32 data
//   header := { field_len:u32 name '=' value }*        (field_len = |name| + 1 + |value|)
//   BAG_HEADER  op=0x03 index_pos:u64 conn_count:u32 chunk_count:u32; data = spaces,
//               padded so that the whole record is 4096 bytes (rewritten on Close).
//   CHUNK       op=0x05 compression="none" size:u32; data = CONNECTION and MSG_DATA records
//   MSG_DATA    op=0x02 conn:u32 time:u64 (sec:u32, nsec:u32); data = ROS1 serialisation
//   CONNECTION  op=0x07 conn:u32 topic; data = a header: topic, type, md5sum,
//               message_definition
//   INDEX_DATA  op=0x04 ver=1:u32 conn:u32 count:u32; data = count x (time:u64, offset:u32)
//               (offset of the MSG_DATA record inside the chunk's data), after each chunk
//   CHUNK_INFO  op=0x06 ver=1:u32 chunk_pos:u64 start_time:u64 end_time:u64 count:u32;
//               data = count x (conn:u32, msg_count:u32); at index_pos, after every
//               CONNECTION record is repeated there.
//
// Thread-safety: not thread-safe.
#ifndef FEDEC_TOOLS_ROSBAG_BAG_WRITER_H_
#define FEDEC_TOOLS_ROSBAG_BAG_WRITER_H_

#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/statusor.h"

namespace fedec::rosbag {

struct RosTime {
  uint32_t sec = 0;
  uint32_t nsec = 0;
  static RosTime FromSeconds(double seconds);
  uint64_t Packed() const { return static_cast<uint64_t>(nsec) << 32 | sec; }
};

// A message type as ROS 1 names and fingerprints it.
struct MessageType {
  std::string name;        // "sensor_msgs/Image".
  std::string md5sum;      // 32 hex digits.
  std::string definition;  // The full .msg text with its dependencies.
};

class BagWriter {
 public:
  // Creates (truncates) `path`. Chunks are closed once they hold `chunk_bytes`.
  static StatusOr<std::unique_ptr<BagWriter>> Create(const std::string& path,
                                                     uint32_t chunk_bytes = 768 * 1024);
  ~BagWriter();

  // Appends one serialised message on `topic` (a connection is made on first use).
  Status Write(const std::string& topic, const MessageType& type, RosTime time,
               std::string_view serialized);
  // Writes the index and the final bag header; the file is complete afterwards.
  Status Close();

  uint64_t bytes_written() const { return position_; }
  uint64_t messages_written() const { return messages_; }

 private:
  struct Connection {
    uint32_t id;
    std::string topic;
    MessageType type;
  };
  struct IndexEntry {
    uint64_t time;
    uint32_t offset;
  };
  BagWriter(std::FILE* file, std::string path, uint32_t chunk_bytes);
  Status Append(std::string_view bytes);
  Status FlushChunk();
  std::string ConnectionRecord(const Connection& c) const;

  std::FILE* file_;
  std::string path_;
  uint32_t chunk_bytes_;
  uint64_t position_ = 0;
  uint64_t messages_ = 0;
  bool closed_ = false;
  std::map<std::string, Connection> connections_;  // By topic.
  std::string chunk_;                              // Data of the open chunk.
  std::map<uint32_t, std::vector<IndexEntry>> chunk_index_;
  uint64_t chunk_start_ = UINT64_MAX, chunk_end_ = 0;
  std::vector<std::string> chunk_infos_;  // Finished CHUNK_INFO records.
};

}  // namespace fedec::rosbag

#endif  // FEDEC_TOOLS_ROSBAG_BAG_WRITER_H_
