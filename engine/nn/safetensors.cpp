#include "engine/nn/safetensors.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "engine/nn/json_reader.hpp"
#include "engine/nn/network.hpp"

namespace bc::nn {

namespace {

constexpr std::uint64_t kMaxHeader = 100u << 20;

std::size_t DtypeSize(const std::string& dtype) {
  if (dtype == "F32") return 4;
  if (dtype == "U8") return 1;
  return 0;
}

std::int64_t ToCount(const JsonValue& v, const std::string& what) {
  if (v.kind != JsonValue::Kind::kNumber || v.number < 0 || v.number != std::floor(v.number) ||
      v.number > 9.0e15) {
    throw std::runtime_error(what + " is not a non-negative integer");
  }
  return static_cast<std::int64_t>(v.number);
}

std::string FormatDouble(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string JoinJoints(const Joints& j) {
  std::string s;
  for (int i = 0; i < kJointCount; ++i) {
    if (i > 0) s += ',';
    s += FormatDouble(j[i]);
  }
  return s;
}

}  // namespace

std::vector<float> SafeTensor::Floats() const {
  if (dtype != "F32") throw std::runtime_error("tensor dtype is " + dtype + ", expected F32");
  std::vector<float> out(bytes.size() / 4);
  std::memcpy(out.data(), bytes.data(), out.size() * 4);  // the station runs little-endian
  return out;
}

const SafeTensor* SafetensorsFile::Find(const std::string& name) const {
  for (const auto& [n, t] : tensors)
    if (n == name) return &t;
  return nullptr;
}

SafeTensor F32Tensor(std::vector<std::int64_t> shape, const float* data) {
  SafeTensor t{"F32", std::move(shape), {}};
  std::int64_t n = 1;
  for (auto d : t.shape) n *= d;
  t.bytes.resize(static_cast<std::size_t>(n) * 4);
  std::memcpy(t.bytes.data(), data, t.bytes.size());
  return t;
}

SafetensorsFile ReadSafetensors(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto fail = [&](const std::string& what) -> std::runtime_error {
    return std::runtime_error(path + ": not a valid safetensors file: " + what);
  };
  if (content.size() < 8) throw fail("shorter than the 8-byte header length");
  std::uint64_t n = 0;
  for (int i = 7; i >= 0; --i) n = (n << 8) | static_cast<unsigned char>(content[i]);
  if (n > kMaxHeader || n > content.size() - 8) {
    throw fail("header length " + std::to_string(n) + " exceeds the file (" +
               std::to_string(content.size()) + " bytes)");
  }
  JsonValue header;
  try {
    header = ParseJson(std::string_view(content).substr(8, n));
  } catch (const std::runtime_error& e) {
    throw fail(std::string("header ") + e.what());
  }
  if (header.kind != JsonValue::Kind::kObject) throw fail("header is not a JSON object");
  const std::size_t data_begin = 8 + n;
  const std::size_t data_size = content.size() - data_begin;
  SafetensorsFile file;
  for (const auto& [name, v] : header.object) {
    if (name == "__metadata__") {
      if (v.kind != JsonValue::Kind::kObject) throw fail("__metadata__ is not an object");
      for (const auto& [k, s] : v.object) {
        if (s.kind != JsonValue::Kind::kString)
          throw fail("metadata \"" + k + "\" is not a string");
        file.metadata[k] = s.string;
      }
      continue;
    }
    const JsonValue* dtype = v.Find("dtype");
    const JsonValue* shape = v.Find("shape");
    const JsonValue* offsets = v.Find("data_offsets");
    if (v.kind != JsonValue::Kind::kObject || !dtype || !shape || !offsets ||
        dtype->kind != JsonValue::Kind::kString || shape->kind != JsonValue::Kind::kArray ||
        offsets->kind != JsonValue::Kind::kArray || offsets->array.size() != 2) {
      throw fail("tensor \"" + name + "\" lacks dtype, shape or data_offsets [begin, end]");
    }
    SafeTensor t;
    t.dtype = dtype->string;
    const std::size_t width = DtypeSize(t.dtype);
    if (width == 0) throw fail("tensor \"" + name + "\" has unsupported dtype " + t.dtype);
    std::int64_t count = 1;
    try {
      for (const JsonValue& d : shape->array) {
        t.shape.push_back(ToCount(d, "shape entry"));
        count *= t.shape.back();
      }
      const std::int64_t begin = ToCount(offsets->array[0], "data offset");
      const std::int64_t end = ToCount(offsets->array[1], "data offset");
      if (end < begin || static_cast<std::uint64_t>(end - begin) != count * width) {
        throw std::runtime_error("data_offsets [" + std::to_string(begin) + ", " +
                                 std::to_string(end) + "] do not fit its shape");
      }
      if (static_cast<std::uint64_t>(end) > data_size) {
        throw std::runtime_error("data is truncated (needs byte " + std::to_string(end) +
                                 ", the file has " + std::to_string(data_size) + ")");
      }
      t.bytes.assign(content.begin() + data_begin + begin, content.begin() + data_begin + end);
    } catch (const std::runtime_error& e) {
      throw fail("tensor \"" + name + "\": " + e.what());
    }
    file.tensors.emplace_back(name, std::move(t));
  }
  return file;
}

void WriteSafetensors(const std::string& path, const SafetensorsFile& file) {
  std::ostringstream h;
  h << '{';
  bool first = true;
  if (!file.metadata.empty()) {
    h << "\"__metadata__\":{";
    for (const auto& [k, v] : file.metadata) {
      h << (first ? "" : ",") << JsonQuote(k) << ':' << JsonQuote(v);
      first = false;
    }
    h << '}';
  }
  std::size_t offset = 0;
  for (const auto& [name, t] : file.tensors) {
    h << (h.tellp() > 1 ? "," : "") << JsonQuote(name) << ":{\"dtype\":\"" << t.dtype
      << "\",\"shape\":[";
    for (std::size_t i = 0; i < t.shape.size(); ++i) h << (i ? "," : "") << t.shape[i];
    h << "],\"data_offsets\":[" << offset << ',' << offset + t.bytes.size() << "]}";
    offset += t.bytes.size();
  }
  h << '}';
  std::string header = h.str();
  while ((8 + header.size()) % 8 != 0) header += ' ';  // align the data, as safetensors does
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error(path + ": cannot write");
  char len[8];
  std::uint64_t n = header.size();
  for (int i = 0; i < 8; ++i) len[i] = static_cast<char>((n >> (8 * i)) & 0xFF);
  out.write(len, 8);
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  for (const auto& [name, t] : file.tensors)
    out.write(reinterpret_cast<const char*>(t.bytes.data()),
              static_cast<std::streamsize>(t.bytes.size()));
  if (!out) throw std::runtime_error(path + ": write failed");
}

void ExportSafetensors(const ModelRecord& model, const std::string& path) {
  const NetShape shape = NetShape::From(model.hyper);
  const std::vector<float> torch = EngineToTorch(shape, model.weights);
  SafetensorsFile file;
  for (const TorchTensor& t : TorchTensors(shape))
    file.tensors.emplace_back(t.name, F32Tensor(t.shape, torch.data() + t.offset));
  const HyperParams& hp = model.hyper;
  file.metadata = {
      {"format", "pt"},
      {"bc.arch", model.arch},
      {"bc.rep", std::string(ToString(model.rep))},
      {"bc.history", std::to_string(hp.history)},
      {"bc.lr", FormatDouble(hp.lr)},
      {"bc.batch", std::to_string(hp.batch)},
      {"bc.epochs", std::to_string(hp.epochs)},
      {"bc.seed", std::to_string(hp.seed)},
      {"bc.norm_mean", JoinJoints(model.norm.mean)},
      {"bc.norm_std", JoinJoints(model.norm.std)},
  };
  WriteSafetensors(path, file);
}

namespace {

template <typename T>
T ParseNumber(const std::string& path, const std::string& key, const std::string& s) {
  T v{};
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || s.empty()) {
    throw std::runtime_error(path + ": metadata " + key + " = \"" + s + "\" is not a number");
  }
  return v;
}

Joints ParseJoints(const std::string& path, const std::string& key, const std::string& s) {
  Joints j{};
  std::size_t start = 0;
  for (int i = 0; i < kJointCount; ++i) {
    const std::size_t comma = i + 1 < kJointCount ? s.find(',', start) : s.size();
    if (comma == std::string::npos) {
      throw std::runtime_error(path + ": metadata " + key + " needs 6 comma-separated values");
    }
    const std::string part = s.substr(start, comma - start);
    char* end = nullptr;
    j[i] = std::strtod(part.c_str(), &end);
    if (part.empty() || *end != '\0' || !std::isfinite(j[i])) {
      throw std::runtime_error(path + ": metadata " + key + " has a bad value \"" + part + "\"");
    }
    start = comma + 1;
  }
  return j;
}

std::vector<std::int64_t> ShapeOf(const SafetensorsFile& f, const std::string& path,
                                  const std::string& name, std::size_t rank) {
  const SafeTensor* t = f.Find(name);
  if (t == nullptr) throw std::runtime_error(path + ": missing tensor \"" + name + "\"");
  if (t->shape.size() != rank) {
    throw std::runtime_error(path + ": tensor \"" + name + "\" has rank " +
                             std::to_string(t->shape.size()) + ", expected " +
                             std::to_string(rank));
  }
  return t->shape;
}

}  // namespace

ModelRecord ImportSafetensors(const std::string& path) {
  const SafetensorsFile f = ReadSafetensors(path);
  ModelRecord m;
  HyperParams& hp = m.hyper;
  hp.conv1 = static_cast<int>(ShapeOf(f, path, "encoder.0.weight", 4)[0]);
  hp.conv2 = static_cast<int>(ShapeOf(f, path, "encoder.2.weight", 4)[0]);
  hp.conv3 = static_cast<int>(ShapeOf(f, path, "encoder.4.weight", 4)[0]);
  hp.conv4 = static_cast<int>(ShapeOf(f, path, "encoder.6.weight", 4)[0]);
  hp.feature = static_cast<int>(ShapeOf(f, path, "encoder.9.weight", 2)[0]);
  hp.hidden = static_cast<int>(ShapeOf(f, path, "lstm.weight_hh_l0", 2)[1]);
  const NetShape shape = NetShape::From(hp);
  std::vector<float> torch(static_cast<std::size_t>(ParamLayout(shape).total));
  for (const TorchTensor& t : TorchTensors(shape)) {
    const SafeTensor* s = f.Find(t.name);
    if (s == nullptr) throw std::runtime_error(path + ": missing tensor \"" + t.name + "\"");
    if (s->dtype != "F32" || s->shape != t.shape) {
      auto dims = [](const std::vector<std::int64_t>& shape) {
        std::string out;
        for (std::size_t i = 0; i < shape.size(); ++i) {
          if (i > 0) out += ',';
          out += std::to_string(shape[i]);
        }
        return out;
      };
      const std::string want = dims(t.shape), got = dims(s->shape);
      throw std::runtime_error(path + ": tensor \"" + t.name + "\" is " + s->dtype + " [" + got +
                               "], expected F32 [" + want + "]");
    }
    std::memcpy(torch.data() + t.offset, s->bytes.data(), s->bytes.size());
  }
  for (const auto& [name, t] : f.tensors) {
    bool known = false;
    for (const TorchTensor& e : TorchTensors(shape)) known = known || e.name == name;
    if (!known) throw std::runtime_error(path + ": unexpected tensor \"" + name + "\"");
  }
  m.weights = TorchToEngine(shape, torch);
  for (float w : m.weights)
    if (!std::isfinite(w)) throw std::runtime_error(path + ": weights contain NaN or infinity");

  auto meta = [&](const std::string& key) -> const std::string* {
    const auto it = f.metadata.find(key);
    return it == f.metadata.end() ? nullptr : &it->second;
  };
  if (const std::string* v = meta("bc.arch"); v && *v != "cnn4-lstm") {
    throw std::runtime_error(path + ": architecture \"" + *v + "\" is not cnn4-lstm");
  }
  const std::string* rep = meta("bc.rep");
  if (rep == nullptr) {
    m.notes = "imported without bc.* metadata: delta model, identity normalisation, H = 20";
    m.norm.std.fill(1.0);
    return m;
  }
  const auto parsed = ParseActionRep(*rep);
  if (!parsed) throw std::runtime_error(path + ": metadata bc.rep = \"" + *rep + "\" is unknown");
  m.rep = *parsed;
  auto need = [&](const std::string& key) -> const std::string& {
    const std::string* v = meta(key);
    if (v == nullptr) throw std::runtime_error(path + ": missing metadata " + key);
    return *v;
  };
  hp.history = ParseNumber<int>(path, "bc.history", need("bc.history"));
  if (hp.history < 1) throw std::runtime_error(path + ": metadata bc.history must be >= 1");
  hp.lr = ParseNumber<double>(path, "bc.lr", need("bc.lr"));
  hp.batch = ParseNumber<int>(path, "bc.batch", need("bc.batch"));
  hp.epochs = ParseNumber<int>(path, "bc.epochs", need("bc.epochs"));
  hp.seed = ParseNumber<std::uint64_t>(path, "bc.seed", need("bc.seed"));
  m.norm.mean = ParseJoints(path, "bc.norm_mean", need("bc.norm_mean"));
  m.norm.std = ParseJoints(path, "bc.norm_std", need("bc.norm_std"));
  for (double s : m.norm.std)
    if (!(s > 0)) throw std::runtime_error(path + ": metadata bc.norm_std must be positive");
  return m;
}

}  // namespace bc::nn
