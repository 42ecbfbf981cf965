#include "tools/rosbag/bag_writer.h"

#include <unistd.h>

#include <cstring>
#include <map>
#include <string>

#include "common/base/files.h"
#include "tools/rosbag/ros_messages.h"
#include "gtest/gtest.h"

namespace fedec::rosbag {
namespace {

// A minimal bag 2.0 reader for the tests: it parses records and their header fields.
struct ParsedRecord {
  std::map<std::string, std::string> fields;
  std::string data;
  size_t position = 0;  // Offset of the record in the buffer it was read from.
  size_t size = 0;      // Bytes the whole record takes.
  uint8_t op() const { return static_cast<uint8_t>(fields.at("op")[0]); }
};

template <typename T>
T Get(const std::string& bytes, size_t at = 0) {
  T value;
  std::memcpy(&value, bytes.data() + at, sizeof(T));
  return value;
}

ParsedRecord ParseRecord(const std::string& buffer, size_t pos) {
  ParsedRecord r;
  r.position = pos;
  uint32_t header_len = Get<uint32_t>(buffer, pos);
  size_t at = pos + 4;
  const size_t header_end = at + header_len;
  while (at < header_end) {
    uint32_t field_len = Get<uint32_t>(buffer, at);
    std::string field = buffer.substr(at + 4, field_len);
    size_t eq = field.find('=');
    r.fields[field.substr(0, eq)] = field.substr(eq + 1);
    at += 4 + field_len;
  }
  uint32_t data_len = Get<uint32_t>(buffer, header_end);
  r.data = buffer.substr(header_end + 4, data_len);
  r.size = header_end + 4 + data_len - pos;
  return r;
}

class BagWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/fedec_bag_test.XXXXXX";
    dir_ = ::mkdtemp(tmpl);
    path_ = dir_ + "/run.bag";
  }
  void TearDown() override {
    ::unlink(path_.c_str());
    ::rmdir(dir_.c_str());
  }
  std::string dir_, path_;
};

TEST_F(BagWriterTest, WritesAValidIndexedBag) {
  auto writer = BagWriter::Create(path_, /*chunk_bytes=*/2000);
  ASSERT_TRUE(writer.ok()) << writer.status();
  std::string pixels(24 * 16 * 3, '\x7f');
  for (uint32_t i = 0; i < 10; ++i) {
    RosTime t = RosTime::FromSeconds(100 + i / 15.0);
    ImageMsg image{{i, t, "zed2_left"}, 16, 24, "bgr8", 0, 24 * 3, pixels};
    ASSERT_TRUE((*writer)->Write("/zed2/rgb", ImageType(), t, Serialize(image)).ok());
    OdometryMsg odom;
    odom.header = {i, t, "odom"};
    ASSERT_TRUE((*writer)->Write("/odom", OdometryType(), t, Serialize(odom)).ok());
  }
  ASSERT_TRUE((*writer)->Close().ok());
  EXPECT_EQ((*writer)->messages_written(), 20u);

  std::string bag = *base::ReadFile(path_);
  EXPECT_EQ((*writer)->bytes_written(), bag.size());
  ASSERT_EQ(bag.substr(0, 13), "#ROSBAG V2.0\n");
  ParsedRecord header = ParseRecord(bag, 13);
  EXPECT_EQ(header.op(), 0x03);
  EXPECT_EQ(header.size, 4096u);
  const uint64_t index_pos = Get<uint64_t>(header.fields["index_pos"]);
  const uint32_t conn_count = Get<uint32_t>(header.fields["conn_count"]);
  const uint32_t chunk_count = Get<uint32_t>(header.fields["chunk_count"]);
  EXPECT_EQ(conn_count, 2u);
  EXPECT_GT(chunk_count, 1u) << "2000-byte chunks must split 20 messages";

  // Chunks, each followed by its index records; every index entry points at a message.
  size_t pos = 13 + 4096;
  int messages = 0, chunks = 0;
  while (pos < index_pos) {
    ParsedRecord chunk = ParseRecord(bag, pos);
    ASSERT_EQ(chunk.op(), 0x05) << "at " << pos;
    EXPECT_EQ(chunk.fields["compression"], "none");
    EXPECT_EQ(Get<uint32_t>(chunk.fields["size"]), chunk.data.size());
    ++chunks;
    pos += chunk.size;
    while (pos < index_pos && ParseRecord(bag, pos).op() == 0x04) {
      ParsedRecord index = ParseRecord(bag, pos);
      uint32_t count = Get<uint32_t>(index.fields["count"]);
      ASSERT_EQ(index.data.size(), count * 12u);
      for (uint32_t k = 0; k < count; ++k) {
        uint32_t offset = Get<uint32_t>(index.data, k * 12 + 8);
        ParsedRecord msg = ParseRecord(chunk.data, offset);
        EXPECT_EQ(msg.op(), 0x02);
        EXPECT_EQ(msg.fields["conn"], index.fields["conn"]);
        EXPECT_EQ(msg.fields["time"], index.data.substr(k * 12, 8));
        ++messages;
      }
      pos += index.size;
    }
  }
  EXPECT_EQ(pos, index_pos);
  EXPECT_EQ(messages, 20);
  EXPECT_EQ(chunks, static_cast<int>(chunk_count));

  // At index_pos: every connection, then one chunk info per chunk pointing at its chunk.
  for (uint32_t c = 0; c < conn_count; ++c) {
    ParsedRecord conn = ParseRecord(bag, pos);
    ASSERT_EQ(conn.op(), 0x07);
    pos += conn.size;
  }
  for (uint32_t c = 0; c < chunk_count; ++c) {
    ParsedRecord info = ParseRecord(bag, pos);
    ASSERT_EQ(info.op(), 0x06);
    EXPECT_EQ(ParseRecord(bag, Get<uint64_t>(info.fields["chunk_pos"])).op(), 0x05);
    pos += info.size;
  }
  EXPECT_EQ(pos, bag.size());
}

TEST_F(BagWriterTest, ConnectionRecordsNameTypeAndMd5) {
  auto writer = BagWriter::Create(path_);
  ASSERT_TRUE(writer.ok());
  ImuMsg imu;
  ASSERT_TRUE((*writer)->Write("/imu", ImuType(), RosTime{1, 0}, Serialize(imu)).ok());
  ASSERT_TRUE((*writer)->Close().ok());
  std::string bag = *base::ReadFile(path_);
  ParsedRecord chunk = ParseRecord(bag, 13 + 4096);
  ParsedRecord conn = ParseRecord(chunk.data, 0);
  ASSERT_EQ(conn.op(), 0x07);
  EXPECT_EQ(conn.fields["topic"], "/imu");
  // The connection's data is a bare field list: parse it as a header with no data.
  uint32_t len = static_cast<uint32_t>(conn.data.size());
  std::string as_record(4, '\0');
  std::memcpy(as_record.data(), &len, 4);
  as_record += conn.data + std::string(4, '\0');
  ParsedRecord fields = ParseRecord(as_record, 0);
  EXPECT_EQ(fields.fields["type"], "sensor_msgs/Imu");
  EXPECT_EQ(fields.fields["md5sum"], "6a62c6daae103f4ff57a132d6f95cec2");
  EXPECT_NE(fields.fields["message_definition"].find("MSG: geometry_msgs/Vector3"),
            std::string::npos);
}

TEST_F(BagWriterTest, TopicCannotChangeType) {
  auto writer = BagWriter::Create(path_);
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE((*writer)->Write("/x", ImuType(), RosTime{}, Serialize(ImuMsg{})).ok());
  Status s = (*writer)->Write("/x", OdometryType(), RosTime{}, Serialize(OdometryMsg{}));
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("/x carries sensor_msgs/Imu"), std::string::npos) << s;
}

TEST_F(BagWriterTest, CreateInMissingDirectoryNamesThePath) {
  auto writer = BagWriter::Create(dir_ + "/no/such/dir.bag");
  EXPECT_EQ(writer.status().code(), StatusCode::kNotFound);
  EXPECT_NE(writer.status().message().find("/no/such/dir.bag"), std::string::npos);
}

TEST(RosMessages, SerializedSizesFollowTheRos1Layout) {
  RosHeader h{7, RosTime{1, 2}, "odom"};  // 4 + 8 + (4 + 4) = 20 bytes.
  OdometryMsg odom;
  odom.header = h;
  odom.child_frame_id = "base";  // 4 + 4.
  EXPECT_EQ(Serialize(odom).size(), 20u + 8u + 8u * 85u);
  ImuMsg imu;
  imu.header = h;
  EXPECT_EQ(Serialize(imu).size(), 20u + 8u * 37u);
  std::string pixels(6, 'p');
  ImageMsg image{h, 1, 2, "bgr8", 0, 6, pixels};
  std::string bytes = Serialize(image);
  EXPECT_EQ(bytes.size(), 20u + 4 + 4 + (4 + 4) + 1 + 4 + (4 + 6));
  // Golden prefix: seq 7, stamp (1, 2), "odom" with its u32 length.
  EXPECT_EQ(bytes.substr(0, 20),
            std::string("\x07\0\0\0\x01\0\0\0\x02\0\0\0\x04\0\0\0odom", 20));
  EXPECT_EQ(bytes.substr(bytes.size() - 6), "pppppp");
}

TEST(RosTime, FromSecondsSplitsAndCarries) {
  RosTime t = RosTime::FromSeconds(12.25);
  EXPECT_EQ(t.sec, 12u);
  EXPECT_EQ(t.nsec, 250'000'000u);
  RosTime carry = RosTime::FromSeconds(0.9999999999);
  EXPECT_EQ(carry.sec, 1u);
  EXPECT_EQ(carry.nsec, 0u);
  EXPECT_EQ((RosTime{1, 2}).Packed(), (uint64_t{2} << 32) | 1);
}

}  // namespace
}  // namespace fedec::rosbag
