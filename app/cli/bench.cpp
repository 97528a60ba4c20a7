// `bcstation bench [--json] [--only store,render,train,export,sweep,loop]`: speed figures of the
// station's hot paths. Benchmarks measure; they assert nothing.
#include "app/bench/bench.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

#include "app/bench/sweep.hpp"
#include "app/cli/cli.hpp"
#include "app/cli/flags.hpp"
#include "app/common/error.hpp"
#include "engine/nn/gemm.hpp"
#include "engine/trial_runner.hpp"

namespace bc::app {
namespace {

struct BenchArgs {
  bool json = false;
  std::vector<std::string> only;
  int train_seconds = 10;
  int render_frames = 20000;
  int store_demos = 64;
  int export_demos = 80;
  int jobs = std::thread::hardware_concurrency() >= 2 ? 2 : 1;  // as experiment's default
  int loop_ticks = 100;  // the loop benchmark's demo: 10 s at 10 Hz
};

/// The CPU as /proc/cpuinfo names it, and the OpenBLAS kernels a fair PyTorch
/// baseline needs here: OpenBLAS auto-detects an old core on VMs that hide the
/// CPU model, so `shared/bench/torch_ref.py` must be run with
/// OPENBLAS_CORETYPE set to the best the CPU's flags allow.
nlohmann::json Machine() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, model, flags;
  while (std::getline(in, line) && (model.empty() || flags.empty())) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key = line.substr(0, line.find_first_of(" \t"));
    const std::string value = colon + 2 <= line.size() ? line.substr(colon + 2) : "";
    if (key == "model" && line.rfind("model name", 0) == 0 && model.empty()) model = value;
    if (key == "flags" && flags.empty()) flags = " " + value + " ";
  }
  auto has = [&](const char* f) {
    return flags.find(std::string(" ") + f + " ") != std::string::npos;
  };
  // The kernels the engine names for OpenBLAS itself (engine/nn/gemm.hpp).
  const char* named = nn::OpenBlasCoreTypeFor(nn::CpuIsa());
  const std::string coretype = named != nullptr ? named : "Nehalem";
  return {{"cpu_model", model},
          {"avx2", has("avx2")},
          {"avx512f", has("avx512f")},
          {"torch_ref_openblas_coretype", coretype},
          {"torch_ref_command", "OPENBLAS_CORETYPE=" + coretype +
                                    " /usr/bin/python3 shared/bench/torch_ref.py --threads 2"}};
}

void RunBench(const BenchArgs& a) {
  auto wanted = [&](const std::string& name) {
    return a.only.empty() || std::find(a.only.begin(), a.only.end(), name) != a.only.end();
  };
  for (const auto& n : a.only) {
    if (n != "store" && n != "render" && n != "train" && n != "export" && n != "sweep" &&
        n != "loop") {
      throw CliError("--only: unknown benchmark '" + n +
                     "' (use store, render, train, export, sweep, loop)");
    }
  }
  nlohmann::json out = nlohmann::json::object();
  out["cpu_threads"] = std::thread::hardware_concurrency();
  out["machine"] = Machine();
  if (wanted("store")) {
    const auto dir =
        std::filesystem::temp_directory_path() / ("bcstation-bench-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    try {
      out["store"] = BenchStore(a.store_demos, 100, dir.string());
    } catch (...) {
      std::filesystem::remove_all(dir);
      throw;
    }
    std::filesystem::remove_all(dir);
  }
  if (wanted("export")) {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("bcstation-bench-export-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    try {
      out["export"] = BenchExport(a.export_demos, 100, dir.string());
    } catch (...) {
      std::filesystem::remove_all(dir);
      throw;
    }
    std::filesystem::remove_all(dir);
  }
  if (wanted("render")) out["render"] = BenchRender(a.render_frames);
  if (wanted("train")) out["train"] = BenchTraining(a.train_seconds);
  if (wanted("sweep")) {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("bcstation-bench-sweep-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    try {
      out["sweep"] = BenchSweep(dir.string(), a.jobs);
    } catch (...) {
      std::filesystem::remove_all(dir);
      throw;
    }
    std::filesystem::remove_all(dir);
  }
  if (wanted("loop")) {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("bcstation-bench-loop-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    try {
      out["loop"] = BenchLoop(a.loop_ticks, TrialOptions{}.steps, dir.string());
    } catch (...) {
      std::filesystem::remove_all(dir);
      throw;
    }
    std::filesystem::remove_all(dir);
  }
  if (a.json) {
    std::cout << out.dump() << "\n";
    return;
  }
  for (const auto& [section, figures] : out.items()) {
    if (!figures.is_object()) {
      std::cout << section << ": " << figures.dump() << "\n";
      continue;
    }
    std::cout << section << ":\n";
    for (const auto& [k, v] : figures.items()) std::cout << "  " << k << " = " << v.dump() << "\n";
  }
}

}  // namespace

void AddBenchCommand(CLI::App& app) {
  // Shared with the callback, which CLI11 keeps by value until parsing is done.
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand("bench",
                                     "Measure training windows/s, control-step latency, render, "
                                     "store and export speed, the sweep's cost model, and the 10 Hz "
                                     "loops' timing beside training");
  cmd->add_flag("--json", args->json, "One JSON line instead of a listing");
  cmd->add_option("--only", args->only, "Run only these: store, render, train, export, sweep, loop")
      ->delimiter(',');
  cmd->add_option("--train-seconds", args->train_seconds, "Time budget of the training benchmark")
      ->check(IntIn(1, 600));
  cmd->add_option("--render-frames", args->render_frames, "Frames rendered")
      ->check(IntIn(100, 10000000));
  cmd->add_option("--store-demos", args->store_demos, "Demos of 100 frames appended")
      ->check(IntIn(1, 10000));
  cmd->add_option("--export-demos", args->export_demos,
                  "Demos of 100 frames exported to robomimic HDF5")
      ->check(IntIn(1, 1000));
  cmd->add_option("--jobs", args->jobs, "Jobs of the sweep benchmark (default as experiment's)")
      ->check(IntIn(1, 64));
  cmd->add_option("--loop-ticks", args->loop_ticks,
                  "Ticks of the loop benchmark's demo (10 Hz, wall clock)")
      ->check(IntIn(20, 6000));
  cmd->callback([args] { RunBench(*args); });
}

}  // namespace bc::app
