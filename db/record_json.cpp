#include "db/record_json.hpp"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace bc::db {
namespace {
using nlohmann::json;

json Number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}

double Number(const json& j) {
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
    return std::numeric_limits<double>::quiet_NaN();
  }
  return j.get<double>();
}

json Array(const Joints& v) {
  json a = json::array();
  for (double x : v) a.push_back(Number(x));
  return a;
}

Joints ToJoints(const json& a) {
  if (!a.is_array() || a.size() != kJointCount) {
    throw std::invalid_argument("expected 6 joint values");
  }
  Joints out{};
  for (int i = 0; i < kJointCount; ++i) out[i] = Number(a.at(i));
  return out;
}
}  // namespace

std::string JointsToJson(const Joints& j) { return Array(j).dump(); }
Joints JointsFromJson(const std::string& text) { return ToJoints(json::parse(text)); }

std::string HyperToJson(const HyperParams& h) {
  return json{{"history", h.history}, {"conv1", h.conv1},       {"conv2", h.conv2},
              {"conv3", h.conv3},     {"conv4", h.conv4},       {"feature", h.feature},
              {"hidden", h.hidden},   {"lr", Number(h.lr)},     {"batch", h.batch},
              {"epochs", h.epochs},   {"patience", h.patience}, {"seed", h.seed}}
      .dump();
}

HyperParams HyperFromJson(const std::string& text) {
  const json j = json::parse(text);
  HyperParams h;
  h.history = j.at("history").get<int>();
  h.conv1 = j.at("conv1").get<int>();
  h.conv2 = j.at("conv2").get<int>();
  h.conv3 = j.at("conv3").get<int>();
  h.conv4 = j.at("conv4").get<int>();
  h.feature = j.at("feature").get<int>();
  h.hidden = j.at("hidden").get<int>();
  h.lr = Number(j.at("lr"));
  h.batch = j.at("batch").get<int>();
  h.epochs = j.at("epochs").get<int>();
  // Models stored before the stopping rule ran every epoch.
  h.patience = j.value("patience", 0);
  h.seed = j.at("seed").get<std::uint64_t>();
  return h;
}

std::string NormToJson(const Normalisation& n) {
  return json{{"mean", Array(n.mean)}, {"std", Array(n.std)}}.dump();
}

Normalisation NormFromJson(const std::string& text) {
  const json j = json::parse(text);
  return {ToJoints(j.at("mean")), ToJoints(j.at("std"))};
}

std::string CurveToJson(const std::vector<EpochPoint>& curve) {
  json a = json::array();
  for (const EpochPoint& p : curve) {
    a.push_back({{"epoch", p.epoch},
                 {"train_loss", Number(p.train_loss)},
                 {"val_mse", Number(p.val_mse)},
                 {"seconds", Number(p.seconds)}});
  }
  return a.dump();
}

std::vector<EpochPoint> CurveFromJson(const std::string& text) {
  std::vector<EpochPoint> out;
  for (const json& p : json::parse(text)) {
    out.push_back({p.at("epoch").get<int>(), Number(p.at("train_loss")), Number(p.at("val_mse")),
                   Number(p.at("seconds"))});
  }
  return out;
}

}  // namespace bc::db
