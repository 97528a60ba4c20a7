#include "formats/model_file.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "engine/nn/network.hpp"

namespace bc::formats {

namespace {

constexpr std::uint64_t kMaxNormJsonBytes = 64u << 10;
const std::set<std::string> kKnownKeys = {"bc.arch", "bc.rep",       "bc.history",
                                          "bc.lr",   "bc.batch",     "bc.epochs",
                                          "bc.seed", "bc.norm_mean", "bc.norm_std"};
const char* const kTrainingKeys[] = {"bc.lr", "bc.batch", "bc.epochs", "bc.seed"};

std::string Dims(const std::vector<std::int64_t>& shape) {
  std::string out;
  for (std::size_t i = 0; i < shape.size(); ++i) out += (i ? "," : "") + std::to_string(shape[i]);
  return out;
}

std::string FormatDouble(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest that round-trips
  return std::string(buf, r.ptr);
}

std::string JoinJoints(const Joints& j) {
  std::string s;
  for (int i = 0; i < kJointCount; ++i) s += (i ? "," : "") + FormatDouble(j[i]);
  return s;
}

template <typename T>
T ParseNumber(const std::string& key, const std::string& s) {
  T v{};
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size()) {
    throw FormatError("metadata " + key + " = " + QuoteForMessage(s) + " is not a number");
  }
  return v;
}

int ParseInt(const std::string& key, const std::string& s, int lo, int hi) {
  const std::int64_t v = ParseNumber<std::int64_t>(key, s);
  if (v < lo || v > hi) {
    throw FormatError("metadata " + key + " = " + s + " is outside " + std::to_string(lo) + ".." +
                      std::to_string(hi));
  }
  return static_cast<int>(v);
}

Joints ParseJoints(const std::string& key, const std::string& s) {
  Joints j{};
  std::size_t start = 0;
  for (int i = 0; i < kJointCount; ++i) {
    const std::size_t comma = i + 1 < kJointCount ? s.find(',', start) : s.size();
    if (comma == std::string::npos) {
      throw FormatError("metadata " + key + " needs " + std::to_string(kJointCount) +
                        " comma-separated numbers");
    }
    j[i] = ParseNumber<double>(key, s.substr(start, comma - start));
    start = comma + 1;
  }
  return j;
}

void CheckHistory(int h, const std::string& what) {
  if (h < 1 || h > ModelLimits::kMaxHistory) {
    throw FormatError(what + " = " + std::to_string(h) + " is outside 1.." +
                      std::to_string(ModelLimits::kMaxHistory) + " frames");
  }
}

// One size of the network read from a tensor's shape, bounded before use.
int SizeFrom(const SafetensorsHeader& h, const std::string& name, std::size_t rank,
             std::size_t dim) {
  const TensorEntry* t = h.Find(name);
  if (t == nullptr) throw FormatError("missing tensor \"" + name + "\"");
  if (t->shape.size() != rank) {
    throw FormatError("tensor \"" + name + "\" has rank " + std::to_string(t->shape.size()) +
                      ", expected " + std::to_string(rank));
  }
  const std::int64_t n = t->shape[dim];
  if (n < 1 || n > nn::kMaxLayerWidth) {
    throw FormatError("tensor \"" + name + "\" [" + Dims(t->shape) + "]: size " +
                      std::to_string(n) + " is outside 1.." + std::to_string(nn::kMaxLayerWidth));
  }
  return static_cast<int>(n);
}

// The sizes the file's shapes imply, then every tensor against them: names,
// dtypes and shapes exactly. Allocates only the small tensor list.
std::vector<nn::TorchTensor> CheckArchitecture(const SafetensorsHeader& h, HyperParams& hp) {
  hp.conv1 = SizeFrom(h, "encoder.0.weight", 4, 0);
  hp.conv2 = SizeFrom(h, "encoder.2.weight", 4, 0);
  hp.conv3 = SizeFrom(h, "encoder.4.weight", 4, 0);
  hp.conv4 = SizeFrom(h, "encoder.6.weight", 4, 0);
  hp.feature = SizeFrom(h, "encoder.9.weight", 2, 0);
  hp.hidden = SizeFrom(h, "lstm.weight_hh_l0", 2, 1);
  std::vector<nn::TorchTensor> want;
  try {
    want = nn::TorchTensors(nn::NetShape::From(hp));
  } catch (const std::invalid_argument& e) {
    throw FormatError(std::string("network sizes: ") + e.what());
  }
  for (const nn::TorchTensor& t : want) {
    const TensorEntry* s = h.Find(t.name);
    if (s == nullptr) throw FormatError("missing tensor \"" + t.name + "\"");
    if (s->dtype != "F32" || s->shape != t.shape) {
      throw FormatError("tensor \"" + t.name + "\" is " + s->dtype + " [" + Dims(s->shape) +
                        "], expected F32 [" + Dims(t.shape) + "]");
    }
  }
  for (const TensorEntry& s : h.tensors) {
    bool known = false;
    for (const nn::TorchTensor& t : want) known = known || t.name == s.name;
    if (!known) throw FormatError("unexpected tensor " + QuoteForMessage(s.name));
  }
  return want;
}

// Metadata and options into m (all but the weights and sizes).
void ReadMetadata(const std::map<std::string, std::string>& meta, const ImportOptions& options,
                  ModelRecord& m) {
  auto find = [&](const std::string& key) -> const std::string* {
    const auto it = meta.find(key);
    return it == meta.end() ? nullptr : &it->second;
  };
  for (const auto& [key, value] : meta) {
    if (key.rfind("bc.", 0) == 0 && kKnownKeys.count(key) == 0) {
      throw FormatError("unknown metadata " + QuoteForMessage(key));
    }
  }
  if (const std::string* v = find("bc.arch"); v && *v != "cnn4-lstm") {
    throw FormatError("architecture " + QuoteForMessage(*v) + " is not cnn4-lstm");
  }
  auto refuse_both = [](const std::string& key, const std::string& flag) {
    throw FormatError("the file records " + key + "; " + flag + " would override it");
  };
  std::vector<std::string> given;  // what came from the user, for the notes

  const std::string* rep = find("bc.rep");
  if (rep != nullptr && options.rep) refuse_both("bc.rep", "--rep");
  if (rep != nullptr) {
    const auto parsed = ParseActionRep(*rep);
    if (!parsed) throw FormatError("metadata bc.rep = " + QuoteForMessage(*rep) + " is unknown");
    m.rep = *parsed;
  } else if (options.rep) {
    m.rep = *options.rep;
    given.push_back("rep");
  } else {
    throw FormatError("no bc.rep metadata (a plain state_dict?): give --rep delta|position");
  }

  const std::string* history = find("bc.history");
  if (history != nullptr && options.history) refuse_both("bc.history", "--history");
  if (history != nullptr) {
    m.hyper.history = ParseInt("bc.history", *history, 1, ModelLimits::kMaxHistory);
  } else if (options.history) {
    CheckHistory(*options.history, "--history");
    m.hyper.history = *options.history;
    given.push_back("H");
  } else {
    throw FormatError("no bc.history metadata: give --history H (frames per window)");
  }

  const std::string* mean = find("bc.norm_mean");
  const std::string* std = find("bc.norm_std");
  if ((mean != nullptr) != (std != nullptr)) {
    throw FormatError("metadata has one of bc.norm_mean and bc.norm_std, not both");
  }
  if (mean != nullptr && options.norm) refuse_both("bc.norm_mean/bc.norm_std", "--norm-*");
  if (mean != nullptr) {
    m.norm.mean = ParseJoints("bc.norm_mean", *mean);
    m.norm.std = ParseJoints("bc.norm_std", *std);
    CheckNormalisation(m.norm, "metadata bc.norm_*");
  } else if (options.norm) {
    CheckNormalisation(*options.norm, "the given normalisation");
    m.norm = *options.norm;
    given.push_back("normalisation");
  } else {
    throw FormatError(
        "no bc.norm_mean/bc.norm_std metadata: give --norm-identity or --norm-json FILE");
  }

  int training = 0;
  for (const char* key : kTrainingKeys) training += find(key) != nullptr;
  if (training != 0 && training != 4) {
    throw FormatError("metadata needs all of bc.lr, bc.batch, bc.epochs, bc.seed or none");
  }
  if (training == 4) {
    m.hyper.lr = ParseNumber<double>("bc.lr", *find("bc.lr"));
    if (!(m.hyper.lr > 0 && m.hyper.lr <= ModelLimits::kMaxLr)) {
      throw FormatError("metadata bc.lr = " + *find("bc.lr") + " is not a number in (0, 1]");
    }
    m.hyper.batch = ParseInt("bc.batch", *find("bc.batch"), 1, ModelLimits::kMaxBatch);
    m.hyper.epochs = ParseInt("bc.epochs", *find("bc.epochs"), 1, ModelLimits::kMaxEpochs);
    m.hyper.seed = ParseNumber<std::uint64_t>("bc.seed", *find("bc.seed"));
  }
  if (!given.empty() || training == 0) {
    std::string notes = "imported without bc.* metadata for:";
    for (const std::string& g : given) notes += " " + g;
    if (training == 0) notes += " lr, batch, epochs, seed (unknown; defaults stored)";
    if (!given.empty()) notes += "; rep, H and normalisation as given on import";
    m.notes = notes;
  }
}

}  // namespace

void CheckNormalisation(const Normalisation& norm, const std::string& what) {
  for (int j = 0; j < kJointCount; ++j) {
    const double mean = norm.mean[j], std = norm.std[j];
    if (!std::isfinite(mean) || std::abs(mean) > ModelLimits::kMaxAbsMean) {
      throw FormatError(what + ": mean of " + std::string(kJointNames[j]) + " = " +
                        FormatDouble(mean) + " is not finite within +-" +
                        FormatDouble(ModelLimits::kMaxAbsMean) + " rad");
    }
    if (!(std >= ModelLimits::kMinStd && std <= ModelLimits::kMaxStd)) {
      throw FormatError(what + ": std of " + std::string(kJointNames[j]) + " = " +
                        FormatDouble(std) + " is outside " + FormatDouble(ModelLimits::kMinStd) +
                        ".." + FormatDouble(ModelLimits::kMaxStd) + " rad");
    }
  }
}

ModelRecord ReadModelFile(std::span<const std::uint8_t> bytes, const ImportOptions& options) {
  SafetensorsHeader h;
  try {
    h = ParseSafetensorsHeader(bytes);
  } catch (const FormatError& e) {
    throw FormatError(std::string("not a valid safetensors file: ") + e.what());
  }
  ModelRecord m;
  const std::vector<nn::TorchTensor> want = CheckArchitecture(h, m.hyper);
  ReadMetadata(h.metadata, options, m);
  // Every tensor matched one of `want` exactly and the tensors tile the data,
  // so the torch vector is the data section's size: bounded by the file.
  const nn::NetShape shape = nn::NetShape::From(m.hyper);
  std::vector<float> torch(h.data_size / sizeof(float));
  for (const nn::TorchTensor& t : want) {
    const TensorEntry& s = *h.Find(t.name);
    if (s.end > s.begin) {
      std::memcpy(torch.data() + t.offset, bytes.data() + h.data_begin + s.begin, s.end - s.begin);
    }
  }
  for (float w : torch)
    if (!std::isfinite(w)) throw FormatError("weights contain NaN or infinity");
  try {
    m.weights = nn::TorchToEngine(shape, torch);
  } catch (const std::invalid_argument& e) {
    throw FormatError(e.what());
  }
  return m;
}

ModelRecord ImportSafetensors(const std::string& path, const ImportOptions& options) {
  const std::vector<std::uint8_t> bytes = ReadSafetensorsBytes(path);
  try {
    return ReadModelFile(bytes, options);
  } catch (const FormatError& e) {
    throw FormatError(path + ": " + e.what());
  }
}

std::vector<std::uint8_t> ModelFileBytes(const ModelRecord& model) {
  const nn::NetShape shape = nn::NetShape::From(model.hyper);
  std::vector<float> torch;
  std::vector<nn::TorchTensor> tensors;
  try {
    torch = nn::EngineToTorch(shape, model.weights);
    tensors = nn::TorchTensors(shape);
  } catch (const std::invalid_argument& e) {
    throw FormatError(std::string("model: ") + e.what());
  }
  SafetensorsFile file;
  for (const nn::TorchTensor& t : tensors)
    file.tensors.emplace_back(t.name, F32Tensor(t.shape, torch.data() + t.offset));
  const HyperParams& hp = model.hyper;
  // The trainer runs at least --min-steps Adam steps, so it may run more
  // epochs than asked; the curve has one point per epoch run.
  const int epochs = model.curve.empty() ? hp.epochs : static_cast<int>(model.curve.size());
  file.metadata = {
      {"format", "pt"},
      {"bc.arch", model.arch},
      {"bc.rep", std::string(ToString(model.rep))},
      {"bc.history", std::to_string(hp.history)},
      {"bc.lr", FormatDouble(hp.lr)},
      {"bc.batch", std::to_string(hp.batch)},
      {"bc.epochs", std::to_string(epochs)},
      {"bc.seed", std::to_string(hp.seed)},
      {"bc.norm_mean", JoinJoints(model.norm.mean)},
      {"bc.norm_std", JoinJoints(model.norm.std)},
  };
  return SerializeSafetensors(file);
}

void ExportSafetensors(const ModelRecord& model, const std::string& path) {
  WriteFileBytes(path, ModelFileBytes(model));
}

Normalisation ReadNormalisationJson(const std::string& path) {
  const std::vector<std::uint8_t> bytes = ReadRegularFile(path, kMaxNormJsonBytes);
  Normalisation n;
  try {
    const nlohmann::json j = nlohmann::json::parse(bytes.begin(), bytes.end());
    if (!j.is_object() || j.size() != 2 || !j.contains("mean") || !j.contains("std")) {
      throw FormatError("not {\"mean\": [6 numbers], \"std\": [6 numbers]}");
    }
    for (const char* key : {"mean", "std"}) {
      const nlohmann::json& a = j[key];
      if (!a.is_array() || a.size() != kJointCount) {
        throw FormatError(std::string(key) + " is not an array of 6 numbers");
      }
      for (int i = 0; i < kJointCount; ++i) {
        if (!a[i].is_number()) throw FormatError(std::string(key) + " holds a non-number");
        (key[0] == 'm' ? n.mean : n.std)[i] = a[i].get<double>();
      }
    }
    CheckNormalisation(n, "normalisation");
  } catch (const nlohmann::json::exception& e) {
    std::string what = e.what();
    if (const auto close = what.find("] "); close != std::string::npos) what.erase(0, close + 2);
    throw FormatError(path + ": not JSON: " + what);
  } catch (const FormatError& e) {
    throw FormatError(path + ": " + e.what());
  }
  return n;
}

}  // namespace bc::formats
