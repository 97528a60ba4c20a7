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

/// The 10 Hz loops on the wall clock beside training on every core: a demo of
/// `record_ticks` ticks recorded into a fresh store in `dir` and a trial of
/// `trial_steps` steps (100: a whole trial), in the simulator. Three times:
/// "before" (trainer and loop at inherited scheduling), "trainers_lowered"
/// (trainer threads SCHED_BATCH nice 19) and "after" (that, and the loop
/// SCHED_FIFO where permitted). Each loop: tick period p50/p99/max (ms),
/// late ticks, periods over 110 ms, frame age p50/p99/max (ms from the grab
/// to the end of the tick acting on it), its scheduling; load averages.
/// About 3 x (record_ticks + trial_steps) / 10 seconds and warm-ups. (loop.cpp)
nlohmann::json BenchLoop(int record_ticks, int trial_steps, const std::string& dir);

}  // namespace bc::app
