// CollisionQuality: how well predicted collision probabilities separate sequences that
// collide from those that do not, over (probability, label) pairs: the ROC AUC (the
// probability that a random colliding pair scores above a random free one, ties half),
// precision and recall at a threshold, the positive rate and the mean prediction per
// class. Used on held-out frames (`fedec nav collisions`) and on the candidates a BADGR
// model scored in the loop against the collision oracle (`fedec nav --model`).
//
// Thread-safety: not thread-safe.
#ifndef FEDEC_TOOLS_NAV_COLLISION_QUALITY_H_
#define FEDEC_TOOLS_NAV_COLLISION_QUALITY_H_

#include <cstdint>
#include <vector>

#include "nlohmann/json.hpp"

namespace fedec::nav {

class CollisionQuality {
 public:
  void Add(double p, bool collided);

  int64_t positives() const { return positives_; }
  int64_t negatives() const { return static_cast<int64_t>(pairs_.size()) - positives_; }
  // NaN without both classes.
  double Auc() const;
  // Of the pairs with p >= threshold, the share that collided (NaN if none); of the
  // colliding pairs, the share with p >= threshold (NaN if none).
  double Precision(double threshold) const;
  double Recall(double threshold) const;
  double MeanP(bool collided) const;

  // {pairs, positives, positive_rate, auc, precision_at_0_5, recall_at_0_5,
  //  mean_p_collided, mean_p_free}; NaN as null.
  nlohmann::json ToJson() const;

 private:
  std::vector<std::pair<double, bool>> pairs_;
  int64_t positives_ = 0;
};

}  // namespace fedec::nav

#endif  // FEDEC_TOOLS_NAV_COLLISION_QUALITY_H_
