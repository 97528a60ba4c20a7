// Training throughput and control-step latency of the cnn4-lstm engine
// (bcstation bench). Synthetic demo-shaped data: 8 demos of 100 frames, H = 20.
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <thread>
#include <vector>

#include "app/bench/bench.hpp"
#include "engine/nn/adam.hpp"
#include "engine/nn/batch_trainer.hpp"
#include "engine/nn/gemm.hpp"
#include "engine/nn/network.hpp"
#include "engine/nn/policy.hpp"
#include "engine/nn/profile.hpp"
#include "engine/nn/rng.hpp"
#include "engine/nn/synthetic.hpp"

namespace bc::app {

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// Large single-precision GEMM on `threads` threads at once, each product
// single-threaded (as training runs them), through one backend; GFLOP/s in
// total: the machine's practical peak for that backend. Negative when the
// backend is not built in.
double GemmPeakGflops(int threads, bool openblas) {
  const int n = 768, reps = 4;
  std::vector<double> seconds(threads);
  std::vector<std::thread> pool;
  bool ran = true;
  for (int k = 0; k < threads; ++k) {
    pool.emplace_back([&, k] {
      const Eigen::MatrixXf a = Eigen::MatrixXf::Random(n, n), b = Eigen::MatrixXf::Random(n, n);
      Eigen::MatrixXf c(n, n);
      const auto product = [&] {
        if (openblas) {
          return nn::GemmOpenBlas(false, false, n, n, n, a.data(), n, b.data(), n, 0.0f, c.data(),
                                  n);
        }
        nn::GemmEigen(false, false, n, n, n, a.data(), n, b.data(), n, 0.0f, c.data(), n);
        return true;
      };
      if (!product()) {  // warm-up
        ran = false;
        return;
      }
      const auto t = Clock::now();
      for (int r = 0; r < reps; ++r) product();
      seconds[k] = Seconds(t);
    });
  }
  for (auto& t : pool) t.join();
  if (!ran) return -1.0;
  const double worst = *std::max_element(seconds.begin(), seconds.end());
  return threads * reps * 2.0 * n * n * n / worst / 1e9;
}

// {layer: {"forward": ms, "forward_calls": n, "backward": ..}} per step, in
// thread-milliseconds (the workers' times are summed), plus their "total";
// layers never called are left out.
nlohmann::json LayerBreakdown(const nn::LayerProfile& p, int steps) {
  nlohmann::json out = nlohmann::json::object();
  double total = 0;
  for (int i = 0; i < nn::kLayerCount; ++i) {
    const nn::LayerCounter& c = p.layer[i];
    if (c.calls[0] + c.calls[1] == 0) continue;
    nlohmann::json e;
    for (int pass = 0; pass < 2; ++pass) {
      if (c.calls[pass] == 0) continue;
      const double ms = double(c.ns[pass]) / 1e6 / steps;
      e[pass == 0 ? "forward" : "backward"] = ms;
      e[pass == 0 ? "forward_calls" : "backward_calls"] = double(c.calls[pass]) / steps;
      total += ms;
    }
    out[nn::LayerName(static_cast<nn::Layer>(i))] = e;
  }
  out["total"] = total;
  return out;
}

}  // namespace

nlohmann::json BenchTraining(int seconds_budget) {
  using namespace bc::nn;
  const double budget = std::max(2, seconds_budget);
  const int threads = 2, runs = 2;
  HyperParams hp;  // the paper's network, H = 20, batch 32
  const NetShape shape = NetShape::From(hp);
  std::vector<DemoData> demos;
  for (int i = 0; i < 8; ++i) demos.push_back(MakeSyntheticDemo(i, i % 2 ? 0.7 : -0.7, 100, i));
  std::vector<const DemoData*> ptrs;
  for (const auto& d : demos) ptrs.push_back(&d);
  const Normalisation norm = FitNormalisation(ptrs, ActionRep::kDelta);
  const int run = hp.batch / runs;
  BatchTrainer trainer(shape, hp.history, ActionRep::kDelta, norm, ptrs,
                       ChunkCapacity{run, run + hp.history - 1, runs}, threads);
  std::vector<float> params = InitParams(shape, 1), grads(params.size());
  Adam adam(params.size(), hp.lr);
  Rng rng(5);
  std::vector<Chunk> chunks(runs);
  std::vector<WindowRef> refs;
  double frames = 0;
  auto step = [&] {
    for (Chunk& c : chunks) {
      const int d = static_cast<int>(rng.Below(demos.size()));
      const int t0 = static_cast<int>(rng.Below(WindowCount(demos[d]) - run + 1));
      refs.clear();
      for (int t = t0; t < t0 + run; ++t) refs.push_back({d, t});
      BuildChunk(ptrs, refs, hp.history, c);
      frames += static_cast<double>(c.frames.size());
    }
    trainer.Gradient(params, chunks, grads);
    adam.Step(params, grads, &trainer.pool());
  };
  for (int i = 0; i < 3; ++i) step();  // warm-up
  frames = 0;
  int steps = 0;
  const auto t_train = Clock::now();
  while (steps < 5 || Seconds(t_train) < 0.5 * budget) {
    step();
    ++steps;
  }
  const double train_s = Seconds(t_train);
  const double windows = double(steps) * hp.batch;
  const double timed_frames = frames;  // the profiled steps below add to `frames`
  const double flops = TrainFlops(shape, timed_frames, windows, hp.history);

  // The engine's per-layer counters over a few more steps, outside the timing.
  const int profiled_steps = std::max(5, steps / 4);
  LayerProfile train_profile;
  trainer.EnableProfile(true);
  adam.SetProfile(&train_profile);
  for (int i = 0; i < profiled_steps; ++i) step();
  train_profile.Add(trainer.Profile());
  trainer.EnableProfile(false);
  adam.SetProfile(nullptr);

  // Control step: one Policy::Step per 100 ms tick.
  ModelRecord model;
  model.hyper = hp;
  model.norm = norm;
  model.weights = params;
  Policy policy(model);
  policy.Reset(demos[0].frames[0]);
  Joints next{};
  std::vector<double> lat;
  const auto t_infer = Clock::now();
  for (int i = 0; i < 2000 && (i < 200 || Seconds(t_infer) < 0.2 * budget); ++i) {
    const Frame& f = demos[0].frames[i % demos[0].frames.size()];
    const auto t = Clock::now();
    const Status s = policy.Step(f, demos[0].joints[i % demos[0].joints.size()], next);
    if (i >= 20) lat.push_back(Seconds(t) * 1e3);
    if (!s.ok()) break;
  }
  std::sort(lat.begin(), lat.end());
  const int profiled_ticks = 200;
  policy.EnableProfile(true);
  for (int i = 0; i < profiled_ticks; ++i) {
    const Frame& f = demos[0].frames[i % demos[0].frames.size()];
    if (!policy.Step(f, demos[0].joints[i % demos[0].joints.size()], next).ok()) break;
  }
  const LayerProfile infer_profile = policy.profile();
  policy.EnableProfile(false);
  // Both backends' peaks, measured here, beside the training they bound.
  const nn::GemmBackend& backend = nn::ActiveGemmBackend();
  const double eigen1 = GemmPeakGflops(1, false), eigen2 = GemmPeakGflops(threads, false);
  const double blas1 = GemmPeakGflops(1, true), blas2 = GemmPeakGflops(threads, true);
  const double peak1 = backend.openblas ? blas1 : eigen1, peak2 = backend.openblas ? blas2 : eigen2;
  const double achieved = flops / train_s / 1e9;
  nlohmann::json peaks = {{"eigen", eigen2}, {"eigen_1thread", eigen1}};
  if (blas2 > 0) {
    peaks["openblas"] = blas2;
    peaks["openblas_1thread"] = blas1;
  }
  nlohmann::json out = {
      {"gemm_backend", backend.name},
      {"gemm_backend_why", backend.why},
      {"gemm_peaks_gflops", peaks},
      {"peak_fraction_eigen", achieved / eigen2},
      {"train_windows_per_s", windows / train_s},
      {"infer_step_ms_p50", lat[lat.size() / 2]},
      {"infer_step_ms_p99", lat[std::min(lat.size() - 1, lat.size() * 99 / 100)]},
      {"gflops_achieved", achieved},
      {"gemm_peak_gflops_1thread", peak1},
      {"gemm_peak_gflops", peak2},
      {"peak_fraction", achieved / peak2},
      {"mflop_per_window", flops / windows / 1e6},
      {"distinct_frames_per_window", timed_frames / windows},
      {"threads", threads},
      {"batch", hp.batch},
      {"history", hp.history},
      {"steps", steps},
      {"train_layers_ms_per_step", LayerBreakdown(train_profile, profiled_steps)},
      {"train_layers_profiled_steps", profiled_steps},
      {"infer_layers_ms_per_step", LayerBreakdown(infer_profile, profiled_ticks)},
      {"infer_layers_profiled_steps", profiled_ticks},
  };
  // The ratio to each peak measured here, whichever backend trained.
  if (blas2 > 0) out["peak_fraction_openblas"] = achieved / blas2;
  return out;
}

}  // namespace bc::app
