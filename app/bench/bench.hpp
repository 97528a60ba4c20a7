#pragma once
// Benchmarks behind `bcstation bench` (speed, never correctness). Each returns
// one JSON object of figures; app/cli/bench.cpp runs and prints them.
#include <nlohmann/json.hpp>
#include <string>

namespace bc::app {

/// Store: append `demos` x `frames` frames through the demo writer into a
/// fresh file in `dir`; frames/s, plus loading them back.      (store.cpp)
nlohmann::json BenchStore(int demos, int frames, const std::string& dir);

/// Simulator: render frames/s on one thread.                         (render.cpp)
nlohmann::json BenchRender(int frames);

/// Engine: training windows/s (H=20, demo-shaped data) and control-step
/// latency p50/p99, plus the engine's per-layer counters for both
/// (train_layers_ms_per_step, infer_layers_ms_per_step).     (training.cpp)
nlohmann::json BenchTraining(int seconds_budget);

/// Datasets: `dataset export` of `demos` x `frames` frames from a fresh
/// store in `dir` to a robomimic HDF5 file there; ms per 1000 frames.
///                                                             (export.cpp)
nlohmann::json BenchExport(int demos, int frames, const std::string& dir);

}  // namespace bc::app
