#include "engine/nn/batch_trainer.hpp"

#include <algorithm>
#include <stdexcept>

namespace bc::nn {

BatchTrainer::BatchTrainer(const NetShape& shape, int history, ActionRep rep,
                           const Normalisation& norm, std::span<const DemoData* const> demos,
                           const ChunkCapacity& cap, int threads, bool background)
    : shape_(shape),
      history_(history),
      rep_(rep),
      norm_(norm),
      demos_(demos.begin(), demos.end()),
      cap_(cap),
      pool_(std::min(threads, cap.chunks), background),
      chunk_grads_(cap.chunks),
      dy_(pool_.threads()),
      chunk_sse_(cap.chunks) {
  const std::size_t p = ParamLayout(shape).total;
  for (int w = 0; w < pool_.threads(); ++w) {
    nets_.push_back(std::make_unique<Network<float>>(
        shape, Capacity{cap.frames, cap.frames, cap.windows, history, true}));
    dy_[w].resize(std::size_t(shape.joints) * cap.windows);
  }
  for (auto& g : chunk_grads_) g.resize(p);
}

double BatchTrainer::Gradient(std::span<const float> params, std::span<const Chunk> chunks,
                              std::span<float> grads) {
  const int n = static_cast<int>(chunks.size());
  if (n > cap_.chunks) throw std::logic_error("BatchTrainer: more chunks than capacity");
  int total_windows = 0;
  for (const Chunk& c : chunks) total_windows += static_cast<int>(c.windows.size());
  const float scale = 2.f / float(total_windows * shape_.joints);
  auto task = [&](int k, int worker) {
    const Chunk& c = chunks[k];
    Network<float>& net = *nets_[worker];
    const int b = static_cast<int>(c.windows.size());
    net.Encode(params.data(), c.frames.data(), static_cast<int>(c.frames.size()));
    net.Forward(params.data(), c.idx.data(), b, history_);
    const float* y = net.Output();
    float* dy = dy_[worker].data();
    double sse = 0;
    {
      const LayerTimer timer(profile_ ? &profiles_[worker] : nullptr, Layer::kLoss, Pass::kForward);
      for (int w = 0; w < b; ++w) {
        const Joints target = WindowTarget(*demos_[c.windows[w].demo], c.windows[w].t, rep_);
        for (int j = 0; j < shape_.joints; ++j) {
          const float z = static_cast<float>((target[j] - norm_.mean[j]) / norm_.std[j]);
          const float e = y[w * shape_.joints + j] - z;
          sse += double(e) * e;
          dy[w * shape_.joints + j] = scale * e;
        }
      }
    }
    chunk_sse_[k] = sse;
    std::fill(chunk_grads_[k].begin(), chunk_grads_[k].end(), 0.f);
    net.Backward(params.data(), dy, chunk_grads_[k].data());
  };
  pool_.Run(n, task);
  double sse = chunk_sse_[0];
  for (int k = 1; k < n; ++k) sse += chunk_sse_[k];
  // grads = g_0 + g_1 + ... in chunk order for every element, one range of
  // the vector per worker.
  const std::size_t p = grads.size();
  const int parts = pool_.threads();
  const std::size_t per = (p / parts + 15) / 16 * 16;
  auto reduce = [&](int part, int worker) {
    const LayerTimer timer(profile_ ? &profiles_[worker] : nullptr, Layer::kGradReduce,
                           Pass::kForward);
    const std::size_t begin = std::min(p, per * part);
    const std::size_t end = part + 1 == parts ? p : std::min(p, per * (part + 1));
    float* out = grads.data();
    std::copy(chunk_grads_[0].data() + begin, chunk_grads_[0].data() + end, out + begin);
    for (int k = 1; k < n; ++k) {
      const float* g = chunk_grads_[k].data();
      for (std::size_t i = begin; i < end; ++i) out[i] += g[i];
    }
  };
  pool_.Run(parts, reduce);
  return sse / (double(total_windows) * shape_.joints);
}

void BatchTrainer::EnableProfile(bool on) {
  profile_ = on;
  profiles_.assign(nets_.size(), LayerProfile{});
  for (std::size_t w = 0; w < nets_.size(); ++w) nets_[w]->SetProfile(on ? &profiles_[w] : nullptr);
}

LayerProfile BatchTrainer::Profile() const {
  LayerProfile sum;
  for (const LayerProfile& p : profiles_) sum.Add(p);
  return sum;
}

void BatchTrainer::ClearProfile() {
  for (LayerProfile& p : profiles_) p.Clear();
}

double TrainFlops(const NetShape& shape, double frames, double windows, int steps) {
  const ParamLayout l(shape);
  double per_frame = 0;
  for (int i = 0; i < 4; ++i) {
    const ConvShape& c = l.conv[i];
    const double fwd = 2.0 * c.out_c * c.Taps() * c.OutSide() * c.OutSide();
    per_frame += fwd * (i == 0 ? 2 : 3);  // forward, dW, and dX except for the input layer
  }
  per_frame += 3 * 2.0 * l.enc.in * l.enc.out;
  per_frame += 3 * 2.0 * l.lstm.Gates() * l.lstm.in;
  const double per_window =
      3 * 2.0 * l.lstm.Gates() * l.lstm.hidden * (steps - 1) + 3 * 2.0 * l.head.in * l.head.out;
  return frames * per_frame + windows * per_window;
}

}  // namespace bc::nn
