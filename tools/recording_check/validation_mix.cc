#include "tools/recording_check/validation_mix.h"

#include <algorithm>
#include <memory>

#include "common/data/dataset_writer.h"
#include "common/data/split.h"
#include "fmt/format.h"

namespace fedec::recording_check {

StatusOr<MixReport> WriteValidationMix(const data::Dataset& truth, const data::Dataset& imported,
                                       double validation_fraction, uint64_t seed,
                                       const std::string& out_dir) {
  if (truth.size() != imported.size()) {
    return InvalidArgumentError(fmt::format("the truth '{}' has {} rows, the import '{}' {}",
                                            truth.dir(), truth.size(), imported.dir(),
                                            imported.size()));
  }
  for (size_t i = 0; i < truth.size(); ++i) {
    const std::string& a = truth.RelativePath(i, data::ImageColumn::kColor);
    const std::string& b = imported.RelativePath(i, data::ImageColumn::kColor);
    if (a != b) {
      return InvalidArgumentError(
          fmt::format("row {}: colour '{}' in the truth, '{}' in the import", i, a, b));
    }
  }
  // Both folders name their colour images alike, so the split is the same for both.
  const data::SplitIndices split = data::SplitDataset(imported, validation_fraction, seed);
  ASSIGN_OR_RETURN(std::unique_ptr<data::DatasetWriter> writer,
                   data::DatasetWriter::Create(out_dir));
  for (size_t i = 0; i < imported.size(); ++i) {
    const bool validation = std::binary_search(split.validation.begin(), split.validation.end(), i);
    ASSIGN_OR_RETURN(data::Sample s, validation ? truth.Get(i) : imported.Get(i));
    RETURN_IF_ERROR(writer->Append(s));
  }
  RETURN_IF_ERROR(writer->Finish());
  return MixReport{split.train.size(), split.validation.size(), split.validation};
}

}  // namespace fedec::recording_check
