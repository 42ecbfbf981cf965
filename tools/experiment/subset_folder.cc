#include "tools/experiment/subset_folder.h"

#include <filesystem>
#include <sstream>

#include "common/base/files.h"
#include "fmt/format.h"

namespace fedec::experiment {
namespace {

namespace fs = std::filesystem;

// The header and the first `rows` non-empty data lines of `csv`.
StatusOr<std::string> LeadingLines(const std::string& csv, size_t rows, const std::string& where) {
  std::istringstream in(csv);
  std::string out, line;
  size_t kept = 0;
  bool header = true;
  while (std::getline(in, line) && kept < rows) {
    if (line.empty() || line == "\r") continue;
    out += line + "\n";
    if (!header) ++kept;
    header = false;
  }
  if (kept < rows) {
    return InvalidArgumentError(fmt::format("{}: {} rows wanted, data.csv has {}", where, rows, kept));
  }
  return out;
}

Status CheckSameRows(const RobotData& robot, const std::string& dir) {
  ASSIGN_OR_RETURN(std::unique_ptr<data::Dataset> subset, data::Dataset::Open(dir));
  const size_t rows = robot.train_rows.size() + robot.validation_rows.size();
  if (subset->size() != rows) {
    return FailedPreconditionError(
        fmt::format("{}: {} rows, want {}", dir, subset->size(), rows));
  }
  for (size_t i = 0; i < rows; ++i) {
    if (subset->RelativePath(i, data::ImageColumn::kColor) !=
        robot.dataset->RelativePath(i, data::ImageColumn::kColor)) {
      return FailedPreconditionError(fmt::format("{}: row {} is not the robot's row {}", dir, i, i));
    }
  }
  data::SplitIndices split = data::SplitDataset(*subset, kRobotValFraction, kRobotSplitSeed);
  if (split.train != robot.train_rows || split.validation != robot.validation_rows) {
    return FailedPreconditionError(fmt::format(
        "{}: fedec-robot would split the kept rows {} / {}, the experiment splits them {} / {}",
        dir, split.train.size(), split.validation.size(), robot.train_rows.size(),
        robot.validation_rows.size()));
  }
  return OkStatus();
}

}  // namespace

Status WriteLeadingRowsFolder(const RobotData& robot, const std::string& dir) {
  const std::string& source = robot.dataset->dir();
  const std::string where = fmt::format("subset of {} for robot {}", source, robot.member.id);
  RETURN_IF_ERROR(base::MakeDirectories(dir));
  ASSIGN_OR_RETURN(std::string csv, base::ReadFile(base::JoinPath(source, "data.csv")));
  ASSIGN_OR_RETURN(std::string kept,
                   LeadingLines(csv, robot.train_rows.size() + robot.validation_rows.size(),
                                where));
  RETURN_IF_ERROR(base::WriteFileAtomically(base::JoinPath(dir, "data.csv"), kept));
  std::error_code error;
  for (const fs::directory_entry& entry : fs::directory_iterator(source, error)) {
    if (entry.path().filename() == "data.csv") continue;
    fs::create_symlink(fs::absolute(entry.path()), fs::path(dir) / entry.path().filename(),
                       error);
    if (error) {
      return InternalError(fmt::format("{}: linking {}: {}", where, entry.path().string(),
                                       error.message()));
    }
  }
  if (error) return InternalError(fmt::format("{}: listing: {}", where, error.message()));
  return CheckSameRows(robot, dir).WithContext(where);
}

}  // namespace fedec::experiment
