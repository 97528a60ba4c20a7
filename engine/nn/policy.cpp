#include "engine/nn/policy.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace bc::nn {

namespace {

const ModelRecord& Checked(const ModelRecord& m) {
  const int need = ParamLayout(NetShape::From(m.hyper)).total;
  if (static_cast<int>(m.weights.size()) != need) {
    throw std::invalid_argument("model has " + std::to_string(m.weights.size()) +
                                " weights, its hyper-parameters need " + std::to_string(need));
  }
  if (m.hyper.history < 1) throw std::invalid_argument("model history must be >= 1");
  return m;
}

}  // namespace

Policy::Policy(const ModelRecord& model)
    : rep_(Checked(model).rep),
      norm_(model.norm),
      history_(model.hyper.history),
      weights_(model.weights.begin(), model.weights.end()),
      net_(NetShape::From(model.hyper),
           Capacity{1, model.hyper.history, 1, model.hyper.history, false}),
      idx_(model.hyper.history) {}

void Policy::Reset(const Frame& first) {
  const std::uint8_t* ptr = first.rgb.data();
  net_.Encode(weights_.data(), &ptr, 1, 0);
  for (int c = 1; c < history_; ++c) net_.CopyPoolColumn(0, c);
  head_ = 0;
}

Status Policy::Step(const Frame& newest, const Joints& current, Joints& next) {
  const std::uint8_t* ptr = newest.rgb.data();
  net_.Encode(weights_.data(), &ptr, 1, head_);
  head_ = (head_ + 1) % history_;
  for (int s = 0; s < history_; ++s) idx_[s] = (head_ + s) % history_;
  net_.Forward(weights_.data(), idx_.data(), 1, history_);
  const Joints out = ToJointPosition(net_.Output(), norm_, rep_, current);
  for (int j = 0; j < kJointCount; ++j) {
    if (!std::isfinite(out[j])) {
      return Status::Fault("policy output for joint " + std::string(kJointNames[j]) +
                           " is not finite");
    }
  }
  next = out;
  return Status::Ok();
}

std::vector<Joints> PredictDemo(const ModelRecord& model, const DemoData& demo) {
  if (demo.frames.empty() || demo.frames.size() != demo.joints.size()) {
    throw std::invalid_argument("demo " + std::to_string(demo.id) +
                                " has no frames or mismatched joint rows");
  }
  Policy policy(model);
  policy.Reset(demo.frames[0]);
  std::vector<Joints> out(demo.frames.size());
  for (std::size_t t = 0; t < demo.frames.size(); ++t) {
    const Status s = policy.Step(demo.frames[t], demo.joints[t], out[t]);
    if (!s.ok()) throw std::runtime_error("step " + std::to_string(t) + ": " + s.what());
  }
  return out;
}

}  // namespace bc::nn
