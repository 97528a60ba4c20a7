#include "engine/nn/network.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "engine/nn/eigen_views.hpp"
#include "engine/nn/rng.hpp"

namespace bc::nn {

NetShape NetShape::From(const HyperParams& h) {
  NetShape s;
  s.c1 = h.conv1;
  s.c2 = h.conv2;
  s.c3 = h.conv3;
  s.c4 = h.conv4;
  s.feature = h.feature;
  s.hidden = h.hidden;
  return s;
}

namespace {

void CheckWidth(const char* what, int n) {
  if (n < 1 || n > kMaxLayerWidth) {
    throw std::invalid_argument(std::string(what) + " " + std::to_string(n) + " is outside 1.." +
                                std::to_string(kMaxLayerWidth));
  }
}

}  // namespace

ParamLayout::ParamLayout(const NetShape& s) {
  if (s.side % 16 != 0 || s.side < 16 || s.side > kMaxSide) {
    throw std::invalid_argument("image side " + std::to_string(s.side) +
                                " is not a multiple of 16 in 16.." + std::to_string(kMaxSide));
  }
  CheckWidth("conv1 channels", s.c1);
  CheckWidth("conv2 channels", s.c2);
  CheckWidth("conv3 channels", s.c3);
  CheckWidth("conv4 channels", s.c4);
  CheckWidth("feature size", s.feature);
  CheckWidth("hidden size", s.hidden);
  CheckWidth("joint count", s.joints);
  // Each layer's count fits int with these bounds (<= 4096^2 * 25 for a conv;
  // LinearShape / LstmShape check theirs); the sum is checked here.
  const int ch[5] = {3, s.c1, s.c2, s.c3, s.c4};
  int side = s.side;
  std::int64_t off = 0;
  auto place = [&off](int count) {
    const int at = static_cast<int>(off);
    off += count;
    if (off > std::numeric_limits<int>::max()) {
      throw std::invalid_argument("network has more than 2^31 parameters");
    }
    return at;
  };
  for (int l = 0; l < 4; ++l) {
    conv[l] = l == 0 ? ConvShape{ch[0], ch[1], 5, 2, 2, side}
                     : ConvShape{ch[l], ch[l + 1], 3, 2, 1, side};
    conv_offset[l] = place(conv[l].ParamCount());
    side = conv[l].OutSide();
  }
  enc = LinearShape{s.Flat(), s.feature};
  enc_offset = place(enc.ParamCount());
  lstm = LstmShape{s.feature, s.hidden};
  lstm_offset = place(lstm.ParamCount());
  head = LinearShape{s.hidden, s.joints};
  head_offset = place(head.ParamCount());
  total = static_cast<int>(off);
}

std::vector<TorchTensor> TorchTensors(const NetShape& s) {
  const ParamLayout l(s);
  std::vector<TorchTensor> t;
  const int torch_index[4] = {0, 2, 4, 6};
  for (int i = 0; i < 4; ++i) {
    const ConvShape& c = l.conv[i];
    const std::string p = "encoder." + std::to_string(torch_index[i]);
    t.push_back({p + ".weight", {c.out_c, c.in_c, c.k, c.k}, l.conv_offset[i], c.WeightCount()});
    t.push_back({p + ".bias", {c.out_c}, l.conv_offset[i] + c.WeightCount(), c.out_c});
  }
  t.push_back({"encoder.9.weight", {l.enc.out, l.enc.in}, l.enc_offset, l.enc.WeightCount()});
  t.push_back({"encoder.9.bias", {l.enc.out}, l.enc_offset + l.enc.WeightCount(), l.enc.out});
  const LstmShape& m = l.lstm;
  const int o = l.lstm_offset;
  t.push_back({"lstm.weight_ih_l0", {m.Gates(), m.in}, o + m.WihOffset(), m.Gates() * m.in});
  t.push_back(
      {"lstm.weight_hh_l0", {m.Gates(), m.hidden}, o + m.WhhOffset(), m.Gates() * m.hidden});
  t.push_back({"lstm.bias_ih_l0", {m.Gates()}, o + m.BihOffset(), m.Gates()});
  t.push_back({"lstm.bias_hh_l0", {m.Gates()}, o + m.BhhOffset(), m.Gates()});
  t.push_back({"head.weight", {l.head.out, l.head.in}, l.head_offset, l.head.WeightCount()});
  t.push_back({"head.bias", {l.head.out}, l.head_offset + l.head.WeightCount(), l.head.out});
  return t;
}

namespace {

// Permutes within conv and encoder-Linear weights; to_torch selects the direction.
std::vector<float> Reorder(const NetShape& s, std::span<const float> src, bool to_torch) {
  const ParamLayout l(s);
  if (static_cast<int>(src.size()) != l.total) {
    throw std::invalid_argument("parameter vector has " + std::to_string(src.size()) +
                                " floats, the network needs " + std::to_string(l.total));
  }
  std::vector<float> dst(src.begin(), src.end());
  for (int i = 0; i < 4; ++i) {
    const ConvShape& c = l.conv[i];
    const float* a = src.data() + l.conv_offset[i];
    float* b = dst.data() + l.conv_offset[i];
    for (int o = 0; o < c.out_c; ++o)
      for (int ky = 0; ky < c.k; ++ky)
        for (int kx = 0; kx < c.k; ++kx)
          for (int ch = 0; ch < c.in_c; ++ch) {
            const int eng = ((o * c.k + ky) * c.k + kx) * c.in_c + ch;
            const int tor = ((o * c.in_c + ch) * c.k + ky) * c.k + kx;
            if (to_torch)
              b[tor] = a[eng];
            else
              b[eng] = a[tor];
          }
  }
  const int es = s.EncodedSide();
  const float* a = src.data() + l.enc_offset;
  float* b = dst.data() + l.enc_offset;
  for (int r = 0; r < l.enc.out; ++r)
    for (int y = 0; y < es; ++y)
      for (int x = 0; x < es; ++x)
        for (int ch = 0; ch < s.c4; ++ch) {
          const int eng = r * l.enc.in + (y * es + x) * s.c4 + ch;
          const int tor = r * l.enc.in + (ch * es + y) * es + x;
          if (to_torch)
            b[tor] = a[eng];
          else
            b[eng] = a[tor];
        }
  return dst;
}

}  // namespace

std::vector<float> EngineToTorch(const NetShape& s, std::span<const float> engine) {
  return Reorder(s, engine, true);
}
std::vector<float> TorchToEngine(const NetShape& s, std::span<const float> torch) {
  return Reorder(s, torch, false);
}

std::vector<float> InitParams(const NetShape& s, std::uint64_t seed) {
  const ParamLayout l(s);
  std::vector<float> p(l.total);
  Rng rng(seed);
  auto fill = [&](int off, int n, double bound) {
    for (int i = 0; i < n; ++i) p[off + i] = static_cast<float>(rng.Uniform(-bound, bound));
  };
  for (int i = 0; i < 4; ++i) {
    fill(l.conv_offset[i], l.conv[i].ParamCount(), 1.0 / std::sqrt(l.conv[i].FanIn()));
  }
  fill(l.enc_offset, l.enc.ParamCount(), 1.0 / std::sqrt(l.enc.in));
  fill(l.lstm_offset, l.lstm.ParamCount(), 1.0 / std::sqrt(l.lstm.hidden));
  fill(l.head_offset, l.head.ParamCount(), 1.0 / std::sqrt(l.head.in));
  return p;
}

template <typename S>
Network<S>::Network(const NetShape& shape, const Capacity& cap)
    : shape_(shape),
      layout_(shape),
      cap_(cap),
      conv_{Conv2d<S>(layout_.conv[0]), Conv2d<S>(layout_.conv[1]), Conv2d<S>(layout_.conv[2]),
            Conv2d<S>(layout_.conv[3])},
      enc_{layout_.enc},
      head_{layout_.head},
      lstm_(layout_.lstm) {
  const std::size_t f = cap.frames;
  for (int l = 0; l < 4; ++l) {
    if (l == 0) {
      conv_[0].ReserveBytes(cap.frames);  // the first layer reads the frames' bytes
    } else if (!(direct_[l] = conv_[l].ReserveDirect(cap.frames, cap.train))) {
      conv_[l].Reserve(cap.frames, cap.train);
    }
    const ConvShape& c = layout_.conv[l];
    act_[l].resize(std::size_t(c.out_c) * c.OutSide() * c.OutSide() * f);
    if (cap.train) dact_[l].resize(act_[l].size());
  }
  feat_.resize(std::size_t(shape.feature) * f);
  pool_.resize(std::size_t(layout_.lstm.Gates()) * std::max(cap.pool, cap.frames));
  lstm_.Reserve(cap.windows, cap.steps);
  y_.resize(std::size_t(shape.joints) * cap.windows);
  if (cap.train) {
    dfeat_.resize(feat_.size());
    dpool_.resize(std::size_t(layout_.lstm.Gates()) * f);
    dh_.resize(std::size_t(shape.hidden) * cap.windows);
  }
}

template <typename S>
void Network<S>::Encode(const S* params, const std::uint8_t* const* frames, int n, int first) {
  if (n > cap_.frames || first + n > std::max(cap_.pool, cap_.frames)) {
    throw std::logic_error("Network::Encode beyond capacity");
  }
  frames_ = n;
  // conv1's im2col reads the frames' bytes (x = byte / 255) directly.
  const S* in = nullptr;
  for (int l = 0; l < 4; ++l) {
    if (l == 0) {  // its im2col is inside, block by block
      const LayerTimer timer(profile_, Layer::kConv1, Pass::kForward);
      conv_[0].ForwardBytes(params + layout_.conv_offset[0], frames, n, act_[0].data(), true);
      in = act_[0].data();
      continue;
    }
    const Layer layer = static_cast<Layer>(int(Layer::kConv1) + l);
    if (direct_[l]) {
      const LayerTimer timer(profile_, layer, Pass::kForward);
      conv_[l].ForwardDirect(params + layout_.conv_offset[l], in, n, act_[l].data(), true);
      in = act_[l].data();
      continue;
    }
    {
      const LayerTimer timer(profile_, Layer::kIm2col, Pass::kForward);
      conv_[l].Im2col(in, n);
    }
    const LayerTimer timer(profile_, layer, Pass::kForward);
    conv_[l].FromCols(params + layout_.conv_offset[l], n, act_[l].data(), true);
    in = act_[l].data();
  }
  {
    const LayerTimer timer(profile_, Layer::kEncoder, Pass::kForward);
    enc_.Forward(params + layout_.enc_offset, act_[3].data(), n, feat_.data());
    for (std::size_t k = 0; k < std::size_t(shape_.feature) * n; ++k)
      feat_[k] = feat_[k] > S(0) ? feat_[k] : S(0);
  }
  const LayerTimer timer(profile_, Layer::kLstmProject, Pass::kForward);
  lstm_.Project(params + layout_.lstm_offset, feat_.data(), n,
                pool_.data() + std::size_t(first) * layout_.lstm.Gates());
}

template <typename S>
void Network<S>::CopyPoolColumn(int from, int to) {
  const std::size_t g = layout_.lstm.Gates();
  std::copy(pool_.begin() + from * g, pool_.begin() + (from + 1) * g, pool_.begin() + to * g);
}

template <typename S>
void Network<S>::Forward(const S* params, const int* idx, int windows, int steps) {
  if (windows > cap_.windows || steps > cap_.steps) {
    throw std::logic_error("Network::Forward beyond capacity");
  }
  windows_ = windows;
  {
    const LayerTimer timer(profile_, Layer::kLstm, Pass::kForward);
    lstm_.Forward(params + layout_.lstm_offset, pool_.data(), idx, windows, steps);
  }
  const LayerTimer timer(profile_, Layer::kHead, Pass::kForward);
  head_.Forward(params + layout_.head_offset, lstm_.LastHidden(), windows, y_.data());
}

template <typename S>
void Network<S>::Backward(const S* params, const S* dy, S* grads) {
  if (!cap_.train) throw std::logic_error("Network::Backward without train capacity");
  const int n = frames_;
  {
    const LayerTimer timer(profile_, Layer::kHead, Pass::kBackward);
    head_.Backward(params + layout_.head_offset, lstm_.LastHidden(), dy, windows_,
                   grads + layout_.head_offset, dh_.data());
  }
  {
    const LayerTimer timer(profile_, Layer::kLstm, Pass::kBackward);
    const std::size_t pool_size = std::size_t(layout_.lstm.Gates()) * n;
    std::fill(dpool_.begin(), dpool_.begin() + pool_size, S(0));
    lstm_.Backward(params + layout_.lstm_offset, dh_.data(), grads + layout_.lstm_offset,
                   dpool_.data());
  }
  {
    const LayerTimer timer(profile_, Layer::kLstmProject, Pass::kBackward);
    lstm_.ProjectBackward(params + layout_.lstm_offset, feat_.data(), dpool_.data(), n,
                          grads + layout_.lstm_offset, dfeat_.data());
  }
  {
    const LayerTimer timer(profile_, Layer::kEncoder, Pass::kBackward);
    for (std::size_t k = 0; k < std::size_t(shape_.feature) * n; ++k)
      if (feat_[k] <= S(0)) dfeat_[k] = S(0);
    enc_.Backward(params + layout_.enc_offset, act_[3].data(), dfeat_.data(), n,
                  grads + layout_.enc_offset, dact_[3].data());
    const ConvShape& c = layout_.conv[3];
    const std::size_t count = std::size_t(c.out_c) * c.OutSide() * c.OutSide() * n;
    for (std::size_t k = 0; k < count; ++k)
      if (act_[3][k] <= S(0)) dact_[3][k] = S(0);
  }
  // Each col2im writes the previous layer's gradient with its ReLU mask.
  for (int l = 3; l >= 0; --l) {
    {
      const LayerTimer timer(profile_, static_cast<Layer>(int(Layer::kConv1) + l), Pass::kBackward);
      if (l == 0) {
        conv_[0].BackwardBytes(dact_[0].data(), n, grads + layout_.conv_offset[0]);
      } else if (direct_[l]) {  // with the input gradient and its ReLU mask
        conv_[l].BackwardDirect(params + layout_.conv_offset[l], dact_[l].data(), n,
                                grads + layout_.conv_offset[l], dact_[l - 1].data(),
                                act_[l - 1].data());
        continue;
      } else {
        conv_[l].BackwardToCols(params + layout_.conv_offset[l], dact_[l].data(), n,
                                grads + layout_.conv_offset[l], true);
      }
    }
    if (l > 0) {
      const LayerTimer timer(profile_, Layer::kCol2im, Pass::kBackward);
      conv_[l].Col2im(n, dact_[l - 1].data(), act_[l - 1].data());
    }
  }
}

template class Network<float>;
template class Network<double>;

}  // namespace bc::nn
