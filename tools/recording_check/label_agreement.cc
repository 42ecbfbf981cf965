#include "tools/recording_check/label_agreement.h"

#include <cmath>

#include "fmt/format.h"
#include "tools/sim/terrain.h"

namespace fedec::recording_check {
namespace {

// The name of the terrain whose label bytes are (mu, nu), "obstacle" for (0, 0), or
// "other".
const char* TerrainOf(uint8_t mu, uint8_t nu) {
  if (mu == 0 && nu == 0) return "obstacle";
  for (const sim::TerrainSpec& t : sim::AllTerrains()) {
    if (sim::TractionByte(t.mu) == mu && sim::TractionByte(t.nu) == nu) return t.name;
  }
  return "other";
}

}  // namespace

Status AddFrame(const data::Sample& truth, const data::Sample& imported, LabelAgreement& out) {
  if (truth.color.size() != imported.color.size() ||
      cv::norm(truth.color, imported.color, cv::NORM_INF) != 0) {
    return InvalidArgumentError(fmt::format(
        "frame {}: the colour images differ ({}x{} against {}x{}): not the same frame", out.frames,
        truth.color.cols, truth.color.rows, imported.color.cols, imported.color.rows));
  }
  uint64_t inter = 0, uni = 0;
  for (int r = 0; r < truth.path.rows; ++r) {
    for (int c = 0; c < truth.path.cols; ++c) {
      const bool t = truth.path.at<uint8_t>(r, c) != 0, i = imported.path.at<uint8_t>(r, c) != 0;
      out.truth_pixels += t;
      out.imported_pixels += i;
      uni += t || i;
      if (!(t && i)) continue;
      ++inter;
      const uint8_t tm = truth.mu.at<uint8_t>(r, c), tn = truth.nu.at<uint8_t>(r, c);
      TerrainError& e = out.terrains[TerrainOf(tm, tn)];
      const double dm = (imported.mu.at<uint8_t>(r, c) - tm) / 255.0;
      const double dn = (imported.nu.at<uint8_t>(r, c) - tn) / 255.0;
      ++e.pixels;
      e.truth_mu = tm / 255.0, e.truth_nu = tn / 255.0;
      e.mu_abs_sum += std::abs(dm), e.nu_abs_sum += std::abs(dn);
      e.mu_signed_sum += dm, e.nu_signed_sum += dn;
    }
  }
  ++out.frames;
  out.intersection_pixels += inter;
  out.union_pixels += uni;
  if (uni > 0) {
    ++out.frames_with_path;
    out.iou_sum += static_cast<double>(inter) / static_cast<double>(uni);
  }
  return OkStatus();
}

StatusOr<LabelAgreement> CompareLabels(const data::SampleSource& truth,
                                       const data::SampleSource& imported) {
  if (truth.size() != imported.size()) {
    return InvalidArgumentError(
        fmt::format("the truth has {} rows, the import {}", truth.size(), imported.size()));
  }
  LabelAgreement out;
  for (size_t i = 0; i < truth.size(); ++i) {
    ASSIGN_OR_RETURN(data::Sample t, truth.Get(i));
    ASSIGN_OR_RETURN(data::Sample m, imported.Get(i));
    RETURN_IF_ERROR(AddFrame(t, m, out).WithContext(fmt::format("row {}", i)));
  }
  return out;
}

}  // namespace fedec::recording_check
