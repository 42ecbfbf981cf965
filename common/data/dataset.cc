#include "common/data/dataset.h"

#include <exception>

#include "common/base/check.h"
#include "common/base/files.h"
#include "common/data/badgr_fields.h"
#include "common/data/csv.h"
#include "common/data/png_header.h"
#include "fmt/format.h"
#include "opencv2/imgcodecs.hpp"

namespace fedec::data {
namespace {

constexpr uint64_t kMaxCsvBytes = uint64_t{1} << 30;

struct PixelFormat {
  int channels;
  int bit_depth;
  int cv_type;
};

PixelFormat WantedFormat(ImageColumn column) {
  switch (column) {
    case ImageColumn::kColor:
      return {3, 8, CV_8UC3};
    case ImageColumn::kDepth:
      return {1, 16, CV_16UC1};
    default:
      return {1, 8, CV_8UC1};
  }
}

bool IsPng(const std::string& path) {
  return path.size() > 4 && (path.ends_with(".png") || path.ends_with(".PNG"));
}

}  // namespace

const char* ImageColumnName(ImageColumn column) {
  static const char* kNames[kImageColumns] = {"color", "depth", "path", "mu", "nu"};
  return kNames[static_cast<int>(column)];
}

Dataset::Dataset(std::string dir, const DatasetOptions& options)
    : dir_(std::move(dir)),
      options_(options),
      cache_(std::make_unique<SampleCache>(options.cache_bytes)) {}

StatusOr<std::unique_ptr<Dataset>> Dataset::Open(const std::string& dir,
                                                 const DatasetOptions& options) {
  const std::string csv_path = base::JoinPath(dir, "data.csv");
  StatusOr<std::string> text = base::ReadFileCapped(csv_path, kMaxCsvBytes);
  if (!text.ok()) return text.status().WithContext(fmt::format("opening dataset '{}'", dir));
  std::unique_ptr<Dataset> dataset(new Dataset(dir, options));
  RETURN_IF_ERROR(dataset->ParseCsv(*text));
  if (options.check_headers) {
    for (size_t i = 0; i < dataset->rows_.size(); ++i) RETURN_IF_ERROR(dataset->CheckHeaders(i));
  }
  return dataset;
}

std::string Dataset::Where(size_t index) const {
  return fmt::format("dataset '{}', data.csv row {} (line {})", dir_, index, index + 2);
}

StatusOr<Dataset::Columns> Dataset::ParseHeader(std::string_view line) const {
  ASSIGN_OR_RETURN(std::vector<std::string> header, ParseCsvLine(line));
  if (header.size() < kImageColumns) {
    return InvalidArgumentError(fmt::format(
        "dataset '{}': data.csv header has {} columns, want at least 5 (color, depth, path, "
        "mu, nu)",
        dir_, header.size()));
  }
  Columns columns;
  columns.count = header.size();
  for (size_t c = kImageColumns; c < header.size(); ++c) {
    if (header[c] == "actions") columns.actions = static_cast<int>(c);
    if (header[c] == "collision") columns.collision = static_cast<int>(c);
    if (header[c] == "done") columns.done = static_cast<int>(c);
  }
  if ((columns.actions < 0) != (columns.collision < 0) ||
      (columns.actions < 0) != (columns.done < 0)) {
    return InvalidArgumentError(
        fmt::format("dataset '{}': data.csv has some but not all of the BADGR columns actions, "
                    "collision, done",
                    dir_));
  }
  return columns;
}

Status Dataset::ParseRow(std::string_view line, const Columns& columns) {
  const size_t index = rows_.size();
  StatusOr<std::vector<std::string>> fields = ParseCsvLine(line);
  if (!fields.ok()) return fields.status().WithContext(Where(index));
  if (fields->size() != columns.count) {
    return InvalidArgumentError(fmt::format("{}: {} fields, the header has {}", Where(index),
                                            fields->size(), columns.count));
  }
  Row row;
  for (int c = 0; c < kImageColumns; ++c) row.files[c] = (*fields)[c];
  if (columns.actions >= 0) {
    auto actions = ParseActions((*fields)[columns.actions]);
    if (!actions.ok()) return actions.status().WithContext(Where(index) + ": actions");
    row.actions = *std::move(actions);
    auto collision = ParseFlags((*fields)[columns.collision], row.actions.size());
    if (!collision.ok()) return collision.status().WithContext(Where(index) + ": collision");
    row.collision = *std::move(collision);
    auto done = ParseFlags((*fields)[columns.done], row.actions.size());
    if (!done.ok()) return done.status().WithContext(Where(index) + ": done");
    row.done = *std::move(done);
  }
  rows_.push_back(std::move(row));
  return OkStatus();
}

Status Dataset::ParseCsv(const std::string& text) {
  std::vector<std::string_view> lines = SplitLines(text);
  if (lines.empty()) {
    return InvalidArgumentError(fmt::format("dataset '{}': data.csv is empty", dir_));
  }
  ASSIGN_OR_RETURN(const Columns columns, ParseHeader(lines[0]));
  has_actions_ = columns.actions >= 0;
  for (size_t l = 1; l < lines.size(); ++l) {
    if (!lines[l].empty()) RETURN_IF_ERROR(ParseRow(lines[l], columns));
  }
  return OkStatus();
}

Status Dataset::CheckHeaders(size_t index) {
  const Row& row = rows_[index];
  for (int c = 0; c < kImageColumns; ++c) {
    const auto column = static_cast<ImageColumn>(c);
    const std::string path = base::JoinPath(dir_, row.files[c]);
    const std::string what =
        fmt::format("{}: {} '{}'", Where(index), ImageColumnName(column), row.files[c]);
    if (!IsPng(path)) {
      if (!base::PathExists(path)) return NotFoundError(what + ": file does not exist");
      continue;  // Other formats are checked when decoded.
    }
    StatusOr<PngHeader> h = ReadPngHeader(path);
    if (!h.ok()) return h.status().WithContext(what);
    const PixelFormat want = WantedFormat(column);
    if (h->bit_depth != want.bit_depth || h->channels() != want.channels) {
      return InvalidArgumentError(fmt::format("{}: {}-bit with {} channel(s), want {}-bit with {}",
                                              what, h->bit_depth, h->channels(), want.bit_depth,
                                              want.channels));
    }
    if (height_ == 0 && width_ == 0) {
      height_ = static_cast<int>(h->height);
      width_ = static_cast<int>(h->width);
    }
    if (static_cast<int>(h->height) != height_ || static_cast<int>(h->width) != width_) {
      return InvalidArgumentError(fmt::format("{}: {}x{} pixels, the dataset is {}x{}", what,
                                              h->height, h->width, height_, width_));
    }
  }
  return OkStatus();
}

StatusOr<cv::Mat> Dataset::LoadImage(size_t index, ImageColumn column) const {
  const std::string& rel = rows_[index].files[static_cast<int>(column)];
  const std::string path = base::JoinPath(dir_, rel);
  const std::string what = fmt::format("{}: {} '{}'", Where(index), ImageColumnName(column), rel);
  cv::Mat image;
  try {
    image = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const std::exception& e) {
    return InvalidArgumentError(fmt::format("{}: decoding failed: {}", what, e.what()));
  }
  if (image.empty()) {
    if (!base::PathExists(path)) return NotFoundError(what + ": file does not exist");
    return InvalidArgumentError(what + ": not a readable image");
  }
  const PixelFormat want = WantedFormat(column);
  if (image.type() != want.cv_type) {
    return InvalidArgumentError(fmt::format("{}: {}-bit with {} channel(s), want {}-bit with {}",
                                            what, image.elemSize1() * 8, image.channels(),
                                            want.bit_depth, want.channels));
  }
  return image;
}

StatusOr<Sample> Dataset::Get(size_t index) const {
  CHECK_LT(index, rows_.size());
  if (std::optional<Sample> cached = cache_->Lookup(index)) return *std::move(cached);
  Sample s;
  cv::Mat* targets[kImageColumns] = {&s.color, &s.depth, &s.path, &s.mu, &s.nu};
  for (int c = 0; c < kImageColumns; ++c) {
    ASSIGN_OR_RETURN(*targets[c], LoadImage(index, static_cast<ImageColumn>(c)));
    if (targets[c]->size() != s.color.size()) {
      return InvalidArgumentError(
          fmt::format("{}: {} '{}' is {}x{} pixels, the colour image is {}x{}", Where(index),
                      ImageColumnName(static_cast<ImageColumn>(c)), rows_[index].files[c],
                      targets[c]->rows, targets[c]->cols, s.color.rows, s.color.cols));
    }
  }
  const Row& row = rows_[index];
  s.actions = row.actions;
  s.collision = row.collision;
  s.done = row.done;
  cache_->Insert(index, s);
  return s;
}

const std::string& Dataset::RelativePath(size_t index, ImageColumn column) const {
  CHECK_LT(index, rows_.size());
  return rows_[index].files[static_cast<int>(column)];
}

}  // namespace fedec::data
