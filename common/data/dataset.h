// Dataset: a dataset folder in the WayFAST format (FORMAT.md), read as a SampleSource.
//
// Open() reads data.csv and validates every row before returning: the five image files
// exist, and (for PNG files, from their headers, without decoding) have the right bit
// depth, channel count and size; the BADGR columns, when present, parse. Get() decodes a
// row's images and checks them again, so a file changed after Open is still caught.
// Every error names the folder, the file, and the row of data.csv.
//
// Memory: the index of rows (paths and BADGR fields, ~150 bytes a row) plus a
// SampleCache of decoded samples bounded by DatasetOptions::cache_bytes; images are never
// all held at once.
//
// Thread-safety: Get() and the accessors are thread-safe.
#ifndef FEDEC_COMMON_DATA_DATASET_H_
#define FEDEC_COMMON_DATA_DATASET_H_

#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/data/sample.h"
#include "common/data/sample_cache.h"

namespace fedec::data {

struct DatasetOptions {
  size_t cache_bytes = size_t{64} << 20;  // Budget of decoded samples kept in memory.
  bool check_headers = true;              // Read every PNG header in Open().
};

// The five image columns of data.csv, in order.
enum class ImageColumn { kColor = 0, kDepth, kPath, kMu, kNu };
inline constexpr int kImageColumns = 5;
const char* ImageColumnName(ImageColumn column);

class Dataset final : public SampleSource {
 public:
  // `dir` holds data.csv; image paths in it are relative to `dir`.
  static StatusOr<std::unique_ptr<Dataset>> Open(const std::string& dir,
                                                 const DatasetOptions& options = {});

  size_t size() const override { return rows_.size(); }
  StatusOr<Sample> Get(size_t index) const override;

  const std::string& dir() const { return dir_; }
  bool has_actions() const { return has_actions_; }
  // The image size of the first row (0 x 0 for an empty dataset or non-PNG colour).
  int height() const { return height_; }
  int width() const { return width_; }
  // The relative path of row `index`'s image in `column`. REQUIRES: index < size().
  const std::string& RelativePath(size_t index, ImageColumn column) const;
  size_t cache_used_bytes() const { return cache_->used_bytes(); }

 private:
  struct Row {
    std::array<std::string, kImageColumns> files;
    std::vector<std::array<float, 2>> actions;
    std::vector<uint8_t> collision;
    std::vector<uint8_t> done;
  };
  // Where the BADGR columns are in data.csv (-1 when absent) and how many columns it has.
  struct Columns {
    size_t count = 0;
    int actions = -1, collision = -1, done = -1;
  };
  Dataset(std::string dir, const DatasetOptions& options);
  Status ParseCsv(const std::string& text);
  StatusOr<Columns> ParseHeader(std::string_view line) const;
  Status ParseRow(std::string_view line, const Columns& columns);
  Status CheckHeaders(size_t index);
  StatusOr<cv::Mat> LoadImage(size_t index, ImageColumn column) const;
  std::string Where(size_t index) const;

  std::string dir_;
  DatasetOptions options_;
  std::vector<Row> rows_;
  bool has_actions_ = false;
  int height_ = 0;
  int width_ = 0;
  std::unique_ptr<SampleCache> cache_;
};

}  // namespace fedec::data

#endif  // FEDEC_COMMON_DATA_DATASET_H_
