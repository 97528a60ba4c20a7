#include "engine/nn/windows.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace bc::nn {

Joints WindowTarget(const DemoData& d, int t, ActionRep rep) {
  Joints y = d.joints[t + 1];
  if (rep == ActionRep::kDelta)
    for (int j = 0; j < kJointCount; ++j) y[j] -= d.joints[t][j];
  return y;
}

Normalisation FitNormalisation(std::span<const DemoData* const> demos, ActionRep rep) {
  Joints sum{}, sq{};
  long n = 0;
  for (const DemoData* d : demos) {
    for (int t = 0; t < WindowCount(*d); ++t) {
      const Joints y = WindowTarget(*d, t, rep);
      for (int j = 0; j < kJointCount; ++j) {
        sum[j] += y[j];
        sq[j] += y[j] * y[j];
      }
      ++n;
    }
  }
  if (n == 0) throw std::invalid_argument("the training demos have no windows (need >= 2 frames)");
  Normalisation norm;
  for (int j = 0; j < kJointCount; ++j) {
    norm.mean[j] = sum[j] / n;
    const double var = std::max(0.0, sq[j] / n - norm.mean[j] * norm.mean[j]);
    norm.std[j] = std::max(kStdFloor, std::sqrt(var));
  }
  return norm;
}

Joints ToJointPosition(const float* y, const Normalisation& n, ActionRep rep,
                       const Joints& current) {
  Joints out;
  for (int j = 0; j < kJointCount; ++j) {
    out[j] = n.mean[j] + n.std[j] * double(y[j]);
    if (rep == ActionRep::kDelta) out[j] += current[j];
  }
  return out;
}

void BuildChunk(std::span<const DemoData* const> demos, std::span<const WindowRef> windows,
                int history, Chunk& out) {
  out.windows.assign(windows.begin(), windows.end());
  out.frames.clear();
  out.keys.clear();
  const int b = static_cast<int>(windows.size());
  out.idx.resize(std::size_t(history) * b);
  for (int w = 0; w < b; ++w) {
    const WindowRef& ref = windows[w];
    const DemoData& d = *demos[ref.demo];
    for (int s = 0; s < history; ++s) {
      const int f = WindowFrame(ref.t, s, history);
      const std::int64_t key = (std::int64_t(ref.demo) << 32) | f;
      // Windows of a run are contiguous, so a shared frame is usually recent:
      // search from the back.
      int col = -1;
      for (int k = static_cast<int>(out.keys.size()) - 1; k >= 0; --k) {
        if (out.keys[k] == key) {
          col = k;
          break;
        }
      }
      if (col < 0) {
        col = static_cast<int>(out.keys.size());
        out.keys.push_back(key);
        out.frames.push_back(d.frames[f].rgb.data());
      }
      out.idx[std::size_t(s) * b + w] = col;
    }
  }
}

}  // namespace bc::nn
