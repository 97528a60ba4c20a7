#include "app/common/inputs.hpp"

#include <charconv>
#include <limits>
#include <string_view>

#include "app/common/error.hpp"
#include "app/common/limits.hpp"

namespace bc::app {

sim::Bench ParseBench(const std::string& text) {
  if (text == "randomised" || text == "randomized") return sim::Bench::Randomised();
  std::string_view seed = text;
  if (seed.rfind("bench:", 0) == 0) seed.remove_prefix(6);
  std::uint64_t value = 0;
  const auto [end, ec] = std::from_chars(seed.data(), seed.data() + seed.size(), value);
  if (seed.empty() || ec != std::errc() || end != seed.data() + seed.size()) {
    throw CliError("--bench '" + text + "': use randomised or bench:SEED (e.g. bench:1)");
  }
  return sim::Bench::FromSeed(value);
}

ActionRep ParseRep(const std::string& text) {
  const auto rep = ParseActionRep(text);
  if (!rep) throw CliError("--rep '" + text + "': use delta or position");
  return *rep;
}

double PlacementPlan::OffsetFor(int index) const {
  if (alternate_) return index % 2 == 0 ? -1.0 : 1.0;
  return offset_;
}

PlacementPlan ParsePlacementPlan(const std::string& text) {
  if (text == "alternate") return PlacementPlan::Alternate();
  const auto offset = ParsePlacement(text);
  if (!offset) {
    throw CliError("placement '" + text + "': use left, right, alternate or an offset in [-1, 1]");
  }
  return PlacementPlan::At(*offset);
}

double ParsePlacementOffset(const std::string& text) {
  const auto offset = ParsePlacement(text);
  if (!offset) throw CliError("--placement '" + text + "': use left, right or -1..1");
  return *offset;
}

DemoSelection ParseDemoSelection(const std::string& text) {
  DemoSelection out;
  out.text = text;
  if (text == "complete") return out;
  if (text == "all") {
    out.kind = DemoSelection::Kind::kAll;
    return out;
  }
  out.kind = DemoSelection::Kind::kIds;
  constexpr std::int64_t kMaxId = std::numeric_limits<std::int64_t>::max();
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = std::min(text.find(',', pos), text.size());
    const std::string part = text.substr(pos, comma - pos);
    const std::size_t dash = part.find('-', 1);
    const std::string lo_text = part.substr(0, dash);
    const std::string hi_text = dash == std::string::npos ? lo_text : part.substr(dash + 1);
    const auto bad = [&] {
      return CliError("--demos '" + text + "': '" + part +
                      "' is not a demo id or range (use complete, all, or ids like 3,5-9)");
    };
    if (!IntProblem(lo_text, 1, kMaxId).empty() || !IntProblem(hi_text, 1, kMaxId).empty()) {
      throw bad();
    }
    const std::int64_t lo = std::stoll(lo_text), hi = std::stoll(hi_text);
    if (hi < lo || hi - lo >= 100000) throw bad();
    out.ranges.emplace_back(lo, hi);
    pos = comma + 1;
  }
  return out;
}

}  // namespace bc::app
