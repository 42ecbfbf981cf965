// WriteDatasetBag: streams at their rates, and a byte account that adds up to the file.
#include "tools/rosbag/dataset_bag.h"

#include <stdlib.h>
#include <unistd.h>

#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "common/base/files.h"
#include "gtest/gtest.h"

namespace fedec::rosbag {
namespace {

class FramesSource : public data::SampleSource {
 public:
  FramesSource(size_t n, int color_type) : n_(n), color_type_(color_type) {}
  size_t size() const override { return n_; }
  StatusOr<data::Sample> Get(size_t index) const override {
    data::Sample s;
    s.color = cv::Mat(4, 6, color_type_, cv::Scalar::all(double(index)));
    s.depth = cv::Mat(4, 6, CV_16UC1, cv::Scalar(1000));
    return s;
  }

 private:
  size_t n_;
  int color_type_;
};

std::string TempBagPath() {
  char dir[] = "/tmp/fedec_dataset_bag_XXXXXX";
  CHECK(mkdtemp(dir) != nullptr);
  return std::string(dir) + "/run.bag";
}

template <typename T>
T Get(const std::string& bytes, size_t at) {
  T value;
  std::memcpy(&value, bytes.data() + at, sizeof(T));
  return value;
}

// Every record of a bag 2.0 file: (header fields, data).
struct Record {
  std::map<std::string, std::string> fields;
  std::string data;
};
std::vector<Record> ParseRecords(const std::string& buffer, size_t pos, size_t end) {
  std::vector<Record> records;
  while (pos < end) {
    Record r;
    const uint32_t header_len = Get<uint32_t>(buffer, pos);
    size_t at = pos + 4;
    while (at < pos + 4 + header_len) {
      const uint32_t field_len = Get<uint32_t>(buffer, at);
      const std::string field = buffer.substr(at + 4, field_len);
      const size_t eq = field.find('=');
      r.fields[field.substr(0, eq)] = field.substr(eq + 1);
      at += 4 + field_len;
    }
    const uint32_t data_len = Get<uint32_t>(buffer, at);
    r.data = buffer.substr(at + 4, data_len);
    pos = at + 4 + data_len;
    records.push_back(std::move(r));
  }
  return records;
}

// Serialised bytes of each topic's MSG_DATA records, found by parsing the file.
std::map<std::string, std::pair<uint64_t, uint64_t>> MessagesByTopic(const std::string& bag) {
  std::map<std::string, std::string> topic_of_conn;
  std::map<std::string, std::pair<uint64_t, uint64_t>> by_topic;  // (count, bytes).
  const std::string magic = "#ROSBAG V2.0\n";
  for (const Record& r : ParseRecords(bag, magic.size(), bag.size())) {
    if (r.fields.at("op") != std::string(1, '\x05')) continue;  // Only CHUNKs hold messages.
    for (const Record& m : ParseRecords(r.data, 0, r.data.size())) {
      if (m.fields.at("op") == std::string(1, '\x07'))
        topic_of_conn[m.fields.at("conn")] = m.fields.at("topic");
      if (m.fields.at("op") != std::string(1, '\x02')) continue;
      auto& entry = by_topic[topic_of_conn.at(m.fields.at("conn"))];
      entry.first += 1;
      entry.second += m.data.size();
    }
  }
  return by_topic;
}

TEST(DatasetBag, WritesEveryStreamAtItsRateOverTheFramesSpan) {
  const std::string path = TempBagPath();
  StatusOr<BagAccount> account = WriteDatasetBag(FramesSource(3, CV_8UC3), {10, 50, 100}, path);
  ASSERT_TRUE(account.ok()) << account.status();
  EXPECT_DOUBLE_EQ(account->duration_s, 0.3);
  EXPECT_EQ(account->color.messages, 3u);
  EXPECT_EQ(account->depth.messages, 3u);
  EXPECT_EQ(account->odometry.messages, 15u);
  EXPECT_EQ(account->imu.messages, 30u);
}

TEST(DatasetBag, AccountAddsUpToTheFileAndToItsMessages) {
  const std::string path = TempBagPath();
  StatusOr<BagAccount> account = WriteDatasetBag(FramesSource(3, CV_8UC3), {10, 50, 100}, path);
  ASSERT_TRUE(account.ok()) << account.status();
  StatusOr<std::string> bag = base::ReadFile(path);
  ASSERT_TRUE(bag.ok());
  EXPECT_EQ(account->file_bytes, bag->size());
  EXPECT_EQ(account->message_bytes() + account->container_bytes(), bag->size());
  // A 4x6 image: header (seq 4, stamp 8, frame_id 4 + 26), height, width, encoding
  // (4 + 4 / 4 + 5), is_bigendian, step, data (4 + 4*6*channels*depth).
  const uint64_t color_msg = 4 + 8 + 4 + 26 + 4 + 4 + 4 + 4 + 1 + 4 + 4 + 4 * 6 * 3;
  const uint64_t depth_msg = 4 + 8 + 4 + 26 + 4 + 4 + 4 + 5 + 1 + 4 + 4 + 4 * 6 * 2;
  EXPECT_EQ(account->color.serialized_bytes, 3 * color_msg);
  EXPECT_EQ(account->depth.serialized_bytes, 3 * depth_msg);
  auto parsed = MessagesByTopic(*bag);
  EXPECT_EQ(parsed["/camera/color/image_raw"], std::make_pair(uint64_t{3}, 3 * color_msg));
  EXPECT_EQ(parsed["/camera/depth/image_rect_raw"], std::make_pair(uint64_t{3}, 3 * depth_msg));
  EXPECT_EQ(parsed["/odom"],
            std::make_pair(account->odometry.messages, account->odometry.serialized_bytes));
  EXPECT_EQ(parsed["/imu/data"],
            std::make_pair(account->imu.messages, account->imu.serialized_bytes));
  unlink(path.c_str());
}

TEST(DatasetBag, RefusesAColourImageThatIsNotBgr8) {
  StatusOr<BagAccount> account =
      WriteDatasetBag(FramesSource(2, CV_8UC1), {10, 50, 100}, TempBagPath());
  EXPECT_EQ(account.status().code(), StatusCode::kInvalidArgument) << account.status();
}

}  // namespace
}  // namespace fedec::rosbag
