#include "tools/fedec/synthetic_batch.h"

#include "common/nn/random.h"

namespace fedec::tools {

// The peer's make_batch in distribution (normal inputs, uniform mu, a 25 % path,
// uniform actions, 20 % cumulative collisions), from a fixed seed.
models::Batch MakeSyntheticBatch(const models::PresetInfo& p, int batch, uint64_t seed) {
  nn::Rng rng(seed);
  auto fill = [&](nn::Tensor* t, const nn::Shape& shape, auto draw) {
    t->Resize(shape);
    for (int64_t i = 0; i < t->size(); ++i) (*t)[i] = draw();
  };
  models::Batch b;
  fill(&b.image, {batch, 3, p.height, p.width}, [&] { return rng.Normal(); });
  if (p.kind == models::ModelKind::kWayfast) {
    const nn::Shape map = {batch, 1, p.height, p.width};
    fill(&b.depth, map, [&] { return rng.Normal(); });
    fill(&b.label, map, [&] { return rng.Uniform(); });
    fill(&b.mask, map, [&] { return rng.Uniform() < 0.25f ? 1.0f : 0.0f; });
  } else {
    fill(&b.actions, {batch, p.horizon, 2}, [&] { return rng.Uniform(-1.0f, 1.0f); });
    b.label.ResizeZero({batch, p.horizon});
    b.mask.Resize({batch, p.horizon});
    b.mask.Fill(1.0f);
    for (int i = 0; i < batch; ++i) {
      float collided = 0.0f;
      for (int t = 0; t < p.horizon; ++t) {
        if (rng.Uniform() < 0.2f) collided = 1.0f;
        b.label[i * p.horizon + t] = collided;
      }
    }
  }
  return b;
}


}  // namespace fedec::tools
