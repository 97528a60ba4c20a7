#pragma once
// JSON encodings of the structured model fields (hyper-parameters,
// normalisation, curve, per-joint MSE), via nlohmann. Doubles round-trip
// exactly; NaN and infinities, which JSON lacks, are written as the strings
// "nan", "inf", "-inf". Parsing failures throw (nlohmann::json::exception or
// std::invalid_argument, both std::exception).
#include <string>
#include <vector>

#include "engine/records.hpp"

namespace bc::db {

std::string JointsToJson(const Joints& j);
Joints JointsFromJson(const std::string& text);
std::string HyperToJson(const HyperParams& h);
HyperParams HyperFromJson(const std::string& text);
std::string NormToJson(const Normalisation& n);
Normalisation NormFromJson(const std::string& text);
std::string CurveToJson(const std::vector<EpochPoint>& curve);
std::vector<EpochPoint> CurveFromJson(const std::string& text);

}  // namespace bc::db
