#pragma once
// Hostile model files, built in memory from a small valid one: each breaks one
// rule of model_file.hpp and names the fragment its refusal must contain.
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/nn/network.hpp"
#include "formats/model_file.hpp"

namespace bc::formats::testing {

using Json = nlohmann::ordered_json;

inline ModelRecord SmallModel() {
  ModelRecord m;
  m.rep = ActionRep::kPosition;
  m.hyper.feature = 8;
  m.hyper.hidden = 6;
  m.hyper.history = 7;
  m.hyper.lr = 3e-4;
  m.hyper.seed = 42;
  m.norm.mean = {0.1, -0.2, 0.3, 1e-9, 0, 2.5};
  m.norm.std = {0.01, 0.02, 0.03, 0.001, 1, 0.5};
  m.weights = nn::InitParams(nn::NetShape::From(m.hyper), 9);
  return m;
}

/// A file split into its parts, to be edited and joined again.
struct Parts {
  Json header;
  std::vector<std::uint8_t> data;
};

inline std::uint64_t Le64(const std::uint8_t* p) {
  std::uint64_t n = 0;
  for (int i = 7; i >= 0; --i) n = (n << 8) | p[i];
  return n;
}

inline Parts Split(const std::vector<std::uint8_t>& file) {
  const std::uint64_t n = Le64(file.data());
  return {Json::parse(file.begin() + 8, file.begin() + 8 + static_cast<std::ptrdiff_t>(n)),
          {file.begin() + 8 + static_cast<std::ptrdiff_t>(n), file.end()}};
}

/// 8-byte length (`declared`, or the text's), the header text, the data.
inline std::vector<std::uint8_t> Join(const std::string& header_text,
                                      const std::vector<std::uint8_t>& data,
                                      std::uint64_t declared = UINT64_MAX) {
  const std::uint64_t n = declared == UINT64_MAX ? header_text.size() : declared;
  std::vector<std::uint8_t> out;
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(n >> (8 * i)));
  out.insert(out.end(), header_text.begin(), header_text.end());
  out.insert(out.end(), data.begin(), data.end());
  return out;
}
inline std::vector<std::uint8_t> Join(const Parts& p) { return Join(p.header.dump(), p.data); }

inline Parts Good() { return Split(ModelFileBytes(SmallModel())); }

/// The entry of the tensor that ends the data section.
inline std::string LastTensor(const Parts& p) {
  std::string last;
  std::uint64_t end = 0;
  for (const auto& [name, v] : p.header.items()) {
    if (name != "__metadata__" && v["data_offsets"][1].get<std::uint64_t>() >= end) {
      end = v["data_offsets"][1].get<std::uint64_t>();
      last = name;
    }
  }
  return last;
}

inline Parts WithMeta(const std::string& key, const std::string& value) {
  Parts p = Good();
  p.header["__metadata__"][key] = value;
  return p;
}

// The file with tensor `name` claiming `shape` (its data resized to match,
// the offsets re-tiled); the size used is what the shape claims, so an
// unchecked reader would allocate it.
inline std::vector<std::uint8_t> Reshaped(const std::string& name,
                                          std::vector<std::uint64_t> shape) {
  Parts p = Good();
  const auto begin = p.header[name]["data_offsets"][0].get<std::uint64_t>();
  const auto end = p.header[name]["data_offsets"][1].get<std::uint64_t>();
  p.data.erase(p.data.begin() + static_cast<std::ptrdiff_t>(begin),
               p.data.begin() + static_cast<std::ptrdiff_t>(end));
  for (auto& [n, v] : p.header.items()) {
    if (n == "__metadata__") continue;
    for (auto& o : v["data_offsets"])
      if (o.get<std::uint64_t>() > begin) o = o.get<std::uint64_t>() - (end - begin);
  }
  std::uint64_t bytes = 4;
  for (auto d : shape) bytes *= d;  // wraps for the overflow case: the reader refuses first
  p.header[name]["shape"] = shape;
  p.header[name]["data_offsets"] = {begin, begin + bytes};
  return Join(p);
}

struct CraftedCase {
  std::string name;
  std::function<std::vector<std::uint8_t>()> bytes;
  std::string says;  ///< fragment of the one-line refusal
};

inline std::vector<CraftedCase> CraftedCases() {
  std::vector<CraftedCase> c;
  c.push_back({"short", [] { return std::vector<std::uint8_t>{1, 2, 3}; }, "shorter than the 8"});
  c.push_back({"header_longer_than_file", [] { return Join("{}", {}, 1000); },
               "header length 1000 exceeds the file (10 bytes)"});
  c.push_back({"header_claims_4GB", [] { return Join("{}", {}, 4ull << 30); },
               "header length 4294967296 exceeds the file"});
  c.push_back({"header_over_cap", [] { return Join("{}" + std::string(kMaxHeaderBytes, ' '), {}); },
               "over the 1048576-byte cap"});
  c.push_back(
      {"non_json_header", [] { return Join("{not json at all", {}); }, "header is not JSON"});
  c.push_back({"header_not_object", [] { return Join("[1,2]", {}); }, "not a JSON object"});
  c.push_back({"header_nested_deep", [] { return Join(R"({"a":{"shape":[[[1]]]}})", {}); },
               "nests deeper"});
  c.push_back({"duplicate_keys",
               [] {
                 Parts p = Good();
                 std::string text = p.header.dump();
                 const std::string last = LastTensor(p);
                 const std::string entry = "\"" + last + "\":" + p.header[last].dump();
                 text.insert(text.size() - 1, "," + entry);
                 return Join(text, p.data);
               },
               "twice"});
  c.push_back({"unsupported_dtype",
               [] {
                 Parts p = Good();
                 p.header["head.bias"]["dtype"] = "F64";
                 return Join(p);
               },
               "unsupported dtype \"F64\""});
  c.push_back({"weights_not_f32",
               [] {
                 Parts p = Good();
                 p.header["head.bias"]["dtype"] = "U8";
                 p.header["head.bias"]["shape"] = {24};
                 return Join(p);
               },
               "tensor \"head.bias\" is U8 [24], expected F32 [6]"});
  c.push_back({"wrong_shape",
               [] {
                 Parts p = Good();
                 p.header["head.bias"]["shape"] = {2, 3};
                 return Join(p);
               },
               "tensor \"head.bias\" is F32 [2,3], expected F32 [6]"});
  c.push_back({"zero_width_network",
               [] {
                 return Reshaped("encoder.0.weight", {0, 3, 5, 5});
               },
               "tensor \"encoder.0.weight\" [0,3,5,5]: size 0 is outside 1..4096"});
  c.push_back({"shape_does_not_fit_offsets",
               [] {
                 Parts p = Good();
                 p.header["encoder.0.weight"]["shape"] = {1, 3, 5, 5};
                 return Join(p);
               },
               "do not fit its shape"});
  c.push_back({"lstm_0x10000",
               [] {
                 return Reshaped("lstm.weight_hh_l0", {0, 10000});
               },
               "size 10000 is outside 1..4096"});
  c.push_back({"lstm_40000x10000",
               [] {
                 return Reshaped("lstm.weight_hh_l0", {40000, 10000});
               },
               "needs more bytes than the data section has"});
  c.push_back({"shape_product_overflows",
               [] {
                 return Reshaped("lstm.weight_hh_l0", {1ull << 62, 1ull << 62});
               },
               "overflows 64 bits"});
  c.push_back({"negative_shape",
               [] {
                 Parts p = Good();
                 p.header["head.bias"]["shape"] = {-6};
                 return Join(p);
               },
               "shape entry is not a non-negative integer"});
  c.push_back({"overlapping_offsets",
               [] {
                 Parts p = Good();
                 auto& o = p.header[LastTensor(p)]["data_offsets"];
                 o = {o[0].get<std::uint64_t>() - 4, o[1].get<std::uint64_t>() - 4};
                 p.data.resize(p.data.size() - 4);
                 return Join(p);
               },
               "overlap in the data"});
  c.push_back({"gap_in_offsets",
               [] {
                 Parts p = Good();
                 auto& o = p.header[LastTensor(p)]["data_offsets"];
                 o = {o[0].get<std::uint64_t>() + 4, o[1].get<std::uint64_t>() + 4};
                 p.data.resize(p.data.size() + 4);
                 return Join(p);
               },
               "belong to no tensor"});
  c.push_back({"offsets_past_the_end",
               [] {
                 Parts p = Good();
                 auto& o = p.header[LastTensor(p)]["data_offsets"];
                 o = {o[0].get<std::uint64_t>() + 4, o[1].get<std::uint64_t>() + 4};
                 return Join(p);
               },
               "run past the data"});
  c.push_back({"trailing_bytes",
               [] {
                 Parts p = Good();
                 p.data.resize(p.data.size() + 16);
                 return Join(p);
               },
               "after the last tensor belong to no tensor"});
  c.push_back({"missing_tensor",
               [] {
                 Parts p = Good();
                 const std::string last = LastTensor(p);
                 const auto size = p.header[last]["data_offsets"][1].get<std::uint64_t>() -
                                   p.header[last]["data_offsets"][0].get<std::uint64_t>();
                 p.header.erase(last);
                 p.data.resize(p.data.size() - size);
                 return Join(p);
               },
               "missing tensor \"head.bias\""});
  c.push_back(
      {"extra_tensor",
       [] {
         Parts p = Good();
         const auto end = p.data.size();
         p.header["extra"] = {{"dtype", "F32"}, {"shape", {1}}, {"data_offsets", {end, end + 4}}};
         p.data.resize(end + 4);
         return Join(p);
       },
       "unexpected tensor \"extra\""});
  c.push_back({"nan_weight",
               [] {
                 Parts p = Good();
                 for (int i = 0; i < 4; ++i) p.data[p.data.size() - 4 + i] = 0xFF;
                 return Join(p);
               },
               "NaN or infinity"});
  c.push_back({"history_100000", [] { return Join(WithMeta("bc.history", "100000")); },
               "bc.history = 100000 is outside 1..200"});
  c.push_back(
      {"history_0", [] { return Join(WithMeta("bc.history", "0")); }, "bc.history = 0 is outside"});
  c.push_back({"batch_minus_1", [] { return Join(WithMeta("bc.batch", "-1")); },
               "bc.batch = -1 is outside"});
  c.push_back({"epochs_minus_1", [] { return Join(WithMeta("bc.epochs", "-1")); },
               "bc.epochs = -1 is outside"});
  c.push_back({"lr_nan", [] { return Join(WithMeta("bc.lr", "nan")); },
               "bc.lr = nan is not a number in (0, 1]"});
  c.push_back({"lr_zero", [] { return Join(WithMeta("bc.lr", "0")); }, "bc.lr = 0"});
  c.push_back({"norm_std_1e-300", [] { return Join(WithMeta("bc.norm_std", "1e-300,1,1,1,1,1")); },
               "std of base = 1e-300 is outside"});
  c.push_back({"norm_mean_inf", [] { return Join(WithMeta("bc.norm_mean", "0,inf,0,0,0,0")); },
               "mean of shoulder = inf is not finite"});
  c.push_back({"norm_five_values", [] { return Join(WithMeta("bc.norm_std", "1,1,1,1,1")); },
               "needs 6 comma-separated numbers"});
  c.push_back({"unknown_rep", [] { return Join(WithMeta("bc.rep", "velocity")); },
               "bc.rep = \"velocity\" is unknown"});
  c.push_back({"unknown_bc_key", [] { return Join(WithMeta("bc.dropout", "0.5")); },
               "unknown metadata \"bc.dropout\""});
  c.push_back({"other_arch", [] { return Join(WithMeta("bc.arch", "resnet")); },
               "architecture \"resnet\" is not cnn4-lstm"});
  c.push_back({"no_bc_metadata",
               [] {
                 Parts p = Good();
                 p.header.erase("__metadata__");
                 return Join(p);
               },
               "no bc.rep metadata"});
  c.push_back({"half_the_training_keys",
               [] {
                 Parts p = Good();
                 p.header["__metadata__"].erase("bc.lr");
                 return Join(p);
               },
               "needs all of bc.lr, bc.batch, bc.epochs, bc.seed or none"});
  return c;
}

}  // namespace bc::formats::testing
