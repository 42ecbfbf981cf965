#include "common/models/model.h"

#include <algorithm>

#include "common/nn/optimizer.h"
#include "fmt/format.h"

namespace fedec::models {

std::vector<Parameter*> Model::parameters() const {
  std::vector<Parameter*> out;
  for (Parameter* p : tensors_) {
    if (p->is_parameter) out.push_back(p);
  }
  return out;
}

int64_t Model::ParameterCount() const {
  int64_t n = 0;
  for (const Parameter* p : tensors_) {
    if (p->is_parameter) n += p->value.size();
  }
  return n;
}

void Model::ZeroGrad() { nn::ZeroGrad(tensors_); }

tensor::ModelState Model::ToModelState() const {
  tensor::ModelState state;
  state.tensors.reserve(tensors_.size());
  for (const Parameter* p : tensors_) {
    tensor::NamedTensor t;
    t.name = p->name;
    t.shape.assign(p->value.shape().begin(), p->value.shape().end());
    t.values.assign(p->value.data(), p->value.data() + p->value.size());
    t.is_parameter = p->is_parameter;
    state.tensors.push_back(std::move(t));
  }
  return state;
}

Status Model::SetLossWeights(const std::vector<float>& weights) {
  if (weights.empty()) return OkStatus();
  return InvalidArgumentError(
      fmt::format("{} has no loss weights; got {}", preset(), weights.size()));
}

Status Model::LoadModelState(const tensor::ModelState& state) {
  Status layout = ToModelState().CheckSameLayout(state);
  if (!layout.ok()) return layout.WithContext("loading a state into model " + preset());
  Status well_formed = state.CheckWellFormed();
  if (!well_formed.ok()) return well_formed.WithContext("loading a state into model " + preset());
  for (size_t i = 0; i < tensors_.size(); ++i) {
    const std::vector<float>& v = state.tensors[i].values;
    std::copy(v.begin(), v.end(), tensors_[i]->value.data());
  }
  return OkStatus();
}

}  // namespace fedec::models
