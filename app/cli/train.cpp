// `bcstation train`, `models list`, `model export|import|predict`.
#include <cmath>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <memory>

#include "app/cli/cli.hpp"
#include "app/cli/flags.hpp"
#include "app/common/error.hpp"
#include "app/common/inputs.hpp"
#include "app/common/limits.hpp"
#include "app/common/output_file.hpp"
#include "app/common/progress.hpp"
#include "app/services/training.hpp"
#include "engine/nn/policy.hpp"
#include "engine/recorder.hpp"
#include "formats/model_file.hpp"

namespace bc::app {
namespace {

struct TrainArgs {
  std::string db = kDefaultDb;
  std::string rep = "delta";
  int demos = 8;
  std::uint64_t seed = 0;
  std::uint64_t split_seed = 0;
  int epochs = 100;
  int patience = 10;
  int min_steps = 300;
  std::string driver;
  bool iid = false;
  bool quiet = false;
};

/// What will run, before it runs: the least and most epochs (nn::TrainLength)
/// and when it stops between them; a budget under a third of the defaults'
/// least for these batches gets a warning.
void PrintTrainingPlan(const TrainArgs& a, const nn::TrainProgress& p) {
  const long steps = long(p.epochs) * long(p.batches);
  std::string plan = "train: ";
  if (a.patience > 0 && p.least_epochs < p.epochs) {
    plan += "at least " + std::to_string(p.least_epochs) + " and at most " +
            std::to_string(p.epochs) + " epochs of " + std::to_string(p.batches) +
            " batches (at most " + std::to_string(steps) +
            " Adam steps), stopping once the validation MSE has not improved by 0.5% in " +
            std::to_string(a.patience) + " epochs";
  } else {
    plan += std::to_string(p.epochs) + " epochs of " + std::to_string(p.batches) + " batches, " +
            std::to_string(steps) + " Adam steps";
  }
  if (p.least_epochs > a.epochs || (a.patience == 0 && p.epochs > a.epochs)) {
    plan += " (--min-steps " + std::to_string(a.min_steps) + " needs more than --epochs " +
            std::to_string(a.epochs) + ")";
  }
  std::fprintf(stderr, "%s\n", plan.c_str());
  const TrainArgs defaults;
  HyperParams h;
  h.epochs = defaults.epochs;
  h.patience = defaults.patience;
  const long default_steps =
      long(nn::TrainLength(h, defaults.min_steps, p.batches).least) * long(p.batches);
  if (3 * long(p.least_epochs) * long(p.batches) < default_steps) {
    std::fprintf(stderr,
                 "warning: %ld Adam steps is under a third of the defaults' %ld (--epochs %d "
                 "--min-steps %d); the model will likely be undertrained\n",
                 steps, default_steps, defaults.epochs, defaults.min_steps);
  }
}

void RunTrain(const TrainArgs& a) {
  TrainRequest req;
  req.rep = ParseRep(a.rep);
  req.demos = a.demos;
  req.seed = a.seed;
  req.split_seed = a.split_seed;
  req.epochs = a.epochs;
  req.patience = a.patience;
  req.min_steps = a.min_steps;
  req.driver = a.driver;
  req.iid_batches = a.iid;
  db::Store store = db::Store::OpenForWriting(a.db, db::Store::IfMissing::kRefuse);
  ProgressLine line(!a.quiet);
  bool planned = false;
  const auto progress = [&](const nn::TrainProgress& p) {
    if (!planned) {  // the first step: the trainer has fixed its epochs and batches
      planned = true;
      PrintTrainingPlan(a, p);
    }
    const double done = (p.epoch - 1 + static_cast<double>(p.batch) / std::max(1, p.batches)) /
                        std::max(1, p.epochs);
    char buf[160];
    std::snprintf(buf, sizeof buf, "train %s %s epoch %d/%d loss %.4f val %s ETA %s", a.rep.c_str(),
                  Bar(done).c_str(), p.epoch, p.epochs, p.loss,
                  std::isfinite(p.val_mse) ? (MilliMse(p.val_mse) + "e-3").c_str() : "-",
                  Duration(p.eta_seconds).c_str());
    line.Update(buf, p.batch == p.batches && p.epoch == p.epochs, done);
  };
  const TrainedModel m = TrainAndStore(store, req, progress);
  line.Done();
  const ModelRecord& r = m.record;
  std::printf(
      "model %lld: %s on %zu demos, best epoch %d of %zu, %.1f s\n"
      "  MSE x1e-3 (joint-position space): train %s  val %s  test %s\n",
      static_cast<long long>(m.id), std::string(ToString(r.rep)).c_str(), r.train_demo_ids.size(),
      r.best_epoch, r.curve.size(), r.wall_seconds, MilliMse(r.train_mse.overall).c_str(),
      MilliMse(r.val_mse.overall).c_str(), MilliMse(r.test_mse.overall).c_str());
}

void RunModelsList(const std::string& path) {
  db::Store store = db::Store::OpenReadOnly(path);
  const auto models = store.ListModels();
  if (models.empty()) {
    std::printf("no models in %s\n", path.c_str());
    return;
  }
  std::printf("%5s  %-8s %5s %6s  %8s %8s %8s  %7s  %-16s %s\n", "id", "rep", "demos", "epochs",
              "train", "val", "test", "wall", "created", "experiment");
  for (const ModelRecord& m : models) {
    std::printf("%5lld  %-8s %5zu %6zu  %8s %8s %8s  %6.1fs  %-16s %s\n",
                static_cast<long long>(m.id), std::string(ToString(m.rep)).c_str(),
                m.train_demo_ids.size(), m.curve.size(), MilliMse(m.train_mse.overall).c_str(),
                MilliMse(m.val_mse.overall).c_str(), MilliMse(m.test_mse.overall).c_str(),
                m.wall_seconds, LocalTime(m.created_ms).c_str(),
                m.experiment_id ? std::to_string(*m.experiment_id).c_str() : "-");
  }
  std::printf("MSE x1e-3, joint-position space (rad^2)\n");
}

struct ModelArgs {
  std::string db = kDefaultDb;
  std::int64_t id = 0;
  std::string file;
  std::int64_t demo = 0;
  bool csv = false;
  bool force = false;  ///< export: replace an existing file
};

void RunExport(const ModelArgs& a) {
  const OutputPolicy policy{a.force, a.db};
  CheckOutputTarget(a.file, policy);  // before any work
  db::Store store = db::Store::OpenReadOnly(a.db);
  const ModelRecord m = store.GetModel(a.id);
  std::vector<std::uint8_t> bytes;
  try {
    bytes = formats::ModelFileBytes(m);
  } catch (const std::runtime_error& e) {
    throw CliError(a.file + ": cannot write model " + std::to_string(a.id) + " (" + e.what() + ")");
  }
  WriteOutputFile(a.file, bytes, policy);
  std::printf("wrote model %lld to %s\n", static_cast<long long>(a.id), a.file.c_str());
}

// What a file without bc.* metadata lacks, said by the user (model_file.hpp).
struct ImportArgs {
  std::string rep;
  int history = 0;  ///< 0: not given
  bool norm_identity = false;
  std::string norm_json;
};

formats::ImportOptions ImportOptionsFrom(const ImportArgs& i) {
  formats::ImportOptions o;
  if (!i.rep.empty()) o.rep = ParseRep(i.rep);
  if (i.history != 0) o.history = i.history;
  if (i.norm_identity) {
    o.norm = Normalisation{};
    o.norm->std.fill(1.0);
  }
  if (!i.norm_json.empty()) o.norm = formats::ReadNormalisationJson(i.norm_json);
  return o;
}

void RunImport(const ModelArgs& a, const ImportArgs& i) {
  ModelRecord m;
  try {
    m = formats::ImportSafetensors(a.file, ImportOptionsFrom(i));
  } catch (const formats::FormatError& e) {
    throw CliError(e.what());
  }
  db::Store store = db::Store::OpenForWriting(a.db);
  m.created_ms = UnixMsNow();
  if (m.code_version.empty()) m.code_version = "imported from " + a.file;
  const std::int64_t id = store.InsertModel(m);
  std::printf("imported %s as model %lld (%s, H=%d)\n", a.file.c_str(), static_cast<long long>(id),
              std::string(ToString(m.rep)).c_str(), m.hyper.history);
}

void RunPredict(const ModelArgs& a) {
  db::Store store = db::Store::OpenReadOnly(a.db);
  const ModelRecord m = store.GetModel(a.id);
  const auto demos = LoadDemoData(store, {a.demo});
  const nn::DemoData& d = demos.front();
  std::vector<Joints> pred;
  try {
    pred = nn::PredictDemo(m, d);
  } catch (const std::exception& e) {
    throw CliError("model " + std::to_string(a.id) + " on demo " + std::to_string(a.demo) + ": " +
                   e.what());
  }
  const char* sep = a.csv ? "," : " ";
  std::printf("t%s", sep);
  for (int j = 0; j < kJointCount; ++j) std::printf("true_%s%s", kJointNames[j].data(), sep);
  for (int j = 0; j < kJointCount; ++j) {
    std::printf("pred_%s%s", kJointNames[j].data(), j + 1 < kJointCount ? sep : "\n");
  }
  double sq = 0.0;
  int n = 0;
  for (std::size_t t = 0; t + 1 < d.joints.size() && t < pred.size(); ++t) {
    std::printf("%zu%s", t, sep);
    for (int j = 0; j < kJointCount; ++j) std::printf("%.5f%s", d.joints[t + 1][j], sep);
    for (int j = 0; j < kJointCount; ++j) {
      std::printf("%.5f%s", pred[t][j], j + 1 < kJointCount ? sep : "\n");
      sq += (pred[t][j] - d.joints[t + 1][j]) * (pred[t][j] - d.joints[t + 1][j]);
      ++n;
    }
  }
  if (!a.csv && n > 0) std::printf("MSE x1e-3 over the demo: %s\n", MilliMse(sq / n).c_str());
}

}  // namespace

void AddTrainCommands(CLI::App& app) {
  // Shared with the callbacks, which CLI11 keeps until parsing is done.
  auto t = std::make_shared<TrainArgs>();
  CLI::App* train = app.add_subcommand("train", "Train a cnn4-lstm policy on stored demos");
  AddDbOption(*train, t->db);
  train->add_option("--rep", t->rep, "delta or position")->required();
  train->add_option("--demos", t->demos, "Training demos N (drawn balanced, nested)")
      ->required()
      ->check(IntIn(1, kMaxDemos, kMaxDemosWhy));
  train->add_option("--seed", t->seed, "Initialisation and batch-order seed")->check(Seed());
  train->add_option("--split-seed", t->split_seed, "Seed of the 80/10/10 split and the draw of N")
      ->check(Seed());
  train
      ->add_option("--epochs", t->epochs,
                   "The most epochs (default 100; at least --min-steps Adam steps are run)")
      ->check(IntIn(1, kMaxEpochs));
  train
      ->add_option("--patience", t->patience,
                   "Stop once the validation MSE has not improved by 0.5% in this many epochs "
                   "(default 10; 0: run every epoch)")
      ->check(IntIn(0, kMaxEpochs));
  train->add_option("--min-steps", t->min_steps, "Adam steps at least")
      ->check(IntIn(0, kMaxMinSteps));
  train->add_option("--driver", t->driver, "Only demos of this driver (sim, rehearsal, ssc32)");
  train->add_flag("--iid", t->iid, "I.i.d. window batches (no frame sharing), for comparison");
  train->add_flag("--quiet", t->quiet, "No progress bar");
  train->callback([t] { RunTrain(*t); });

  auto models_db = std::make_shared<std::string>(kDefaultDb);
  CLI::App* models = app.add_subcommand("models", "Trained models");
  models->require_subcommand(1);
  CLI::App* list = models->add_subcommand("list", "One line per model");
  AddDbOption(*list, *models_db);
  list->callback([models_db] { RunModelsList(*models_db); });

  auto m = std::make_shared<ModelArgs>();
  CLI::App* model = app.add_subcommand("model", "Export, import, predict");
  model->require_subcommand(1);
  CLI::App* exp = model->add_subcommand("export", "Write a model as .safetensors (PyTorch names)");
  AddDbOption(*exp, m->db);
  exp->add_option("id", m->id, "Model id")->required()->check(RecordId());
  exp->add_option("-o,--output", m->file, "Output .safetensors file")->required();
  exp->add_flag("--force", m->force, "Replace the file if it exists");
  exp->callback([m] { RunExport(*m); });
  CLI::App* imp = model->add_subcommand("import", "Store a model from a .safetensors file");
  AddDbOption(*imp, m->db);
  imp->add_option("file", m->file, ".safetensors file")->required()->check(CLI::ExistingFile);
  auto im = std::make_shared<ImportArgs>();
  imp->add_option("--rep", im->rep, "delta or position, for a file without bc.rep");
  imp->add_option("--history", im->history, "H frames, for a file without bc.history")
      ->check(CLI::Range(1, formats::ModelLimits::kMaxHistory));
  CLI::Option* norm_id =
      imp->add_flag("--norm-identity", im->norm_identity,
                    "Targets not standardised (mean 0, std 1), for a file without bc.norm_*");
  imp->add_option("--norm-json", im->norm_json,
                  "{\"mean\": [6], \"std\": [6]} radians, for a file without bc.norm_*")
      ->excludes(norm_id);
  imp->callback([m, im] { RunImport(*m, *im); });
  CLI::App* pred = model->add_subcommand("predict", "Per-step predictions on a stored demo");
  AddDbOption(*pred, m->db);
  pred->add_option("id", m->id, "Model id")->required()->check(RecordId());
  pred->add_option("--demo", m->demo, "Demo id")->required()->check(RecordId());
  pred->add_flag("--csv", m->csv, "CSV output");
  pred->callback([m] { RunPredict(*m); });
}

}  // namespace bc::app
