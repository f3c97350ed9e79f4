// Command-line overrides of scenario entries (--gains, --R, --h, ...).
#include "fjr/config/overrides.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string_view>
#include <utility>

#include "detail.hpp"
#include "fjr/config/validate.hpp"
#include "fjr/core/time_grid.hpp"

namespace fjr {

using namespace config_detail;

namespace {

// "best-of:DIR": the best gains of `fjr optimize --out DIR` (DIR/summary.json,
// optimizer.best_gains).
Gains best_gains_of(const std::string& text) {
  const std::string dir = text.substr(std::string_view(kBestOfPrefix).size());
  const std::string file = (std::filesystem::path(dir) / "summary.json").string();
  const char* expected = "best-of:DIR, DIR an `fjr optimize` output folder";
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError("command line", "--gains", expected, file + ": no such file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    throw InputError("command line", "--gains", expected, file + ": not JSON");
  }
  const nlohmann::json* g = nullptr;
  if (j.is_object() && j.contains("optimizer") && j["optimizer"].is_object() &&
      j["optimizer"].contains("best_gains"))
    g = &j["optimizer"]["best_gains"];
  if (!g || !g->is_array() || g->size() != 4)
    throw InputError("command line", "--gains", expected, file + ": no optimizer.best_gains");
  Gains out{};
  for (std::size_t i = 0; i < 4; ++i) {
    if (!(*g)[i].is_number() || !std::isfinite((*g)[i].get<double>()))
      throw InputError("command line", "--gains", expected,
                       file + ": optimizer.best_gains is not four finite numbers");
    out[i] = (*g)[i].get<double>();
  }
  return out;
}

}  // namespace

Gains parse_gains(const std::string& text) {
  if (text.rfind(kBestOfPrefix, 0) == 0) return best_gains_of(text);
  const char* where = "command line";
  const char* expected = "four finite numbers a,b,c,d, or best-of:DIR";
  std::vector<std::string> parts;
  std::string cur;
  for (char ch : text) {
    if (ch == ',') {
      parts.push_back(cur);
      cur.clear();
    } else if (ch != ' ' && ch != '\t') {
      cur += ch;
    }
  }
  parts.push_back(cur);
  if (parts.size() != 4) throw InputError(where, "--gains", expected, "\"" + text + "\"");
  Gains g{};
  for (std::size_t i = 0; i < 4; ++i) {
    auto v = scalar_to_double(parts[i]);
    if (!v || !std::isfinite(*v)) throw InputError(where, "--gains", expected, "\"" + text + "\"");
    g[i] = *v;
  }
  return g;
}

void apply_overrides(Scenario& s, const Overrides& o, Use use) {
  const Ctx c{"command line"};
  Scenario t = s;  // all or nothing
  EpisodeSpec& ep = t.episode;
  if (o.gains) {
    for (double v : *o.gains)
      if (!std::isfinite(v)) c.fail("--gains", "four finite numbers", vec_text(*o.gains, num));
    for (auto& m : ep.members) m.gains = *o.gains;
  }
  if (o.R) {
    if (!(std::isfinite(*o.R) && *o.R > 0)) c.fail("--R", "a positive number", num(*o.R));
    ep.R = *o.R;
  }
  if (o.h) {
    auto h_ns = to_ns(*o.h);
    if (!h_ns || *h_ns <= 0)
      c.fail("--h", "a positive step in seconds that is a whole number of nanoseconds", num(*o.h));
    // T stays what it was; the noise holds and the step-torque time must stay whole steps.
    const std::string problem = regrid_problem(ep, *h_ns);
    if (!problem.empty()) c.fail("--h", problem, num(*o.h));
    ep = regridded(ep, *h_ns);
  }
  if (o.hold) ep.hold = *o.hold;
  if (o.seed)
    for (std::size_t m = 0; m < ep.members.size(); ++m) ep.members[m].seed = *o.seed + m;
  if (o.nodes) {
    c.check_range("--nodes", *o.nodes, 1, kMaxNodes);
    ep.nodes = *o.nodes;
  }
  if (o.domain_id) {
    c.check_range("--domain", *o.domain_id, 0, kMaxDomain);
    t.dds.domain_id = *o.domain_id;
  }
  if (o.realtime_rtf) {
    if (!(std::isfinite(*o.realtime_rtf) && *o.realtime_rtf > 0 && *o.realtime_rtf <= 1000))
      c.fail("--rtf", "a real-time factor in (0, 1000]", num(*o.realtime_rtf));
    ep.pacing.mode = PacingMode::realtime;
    ep.pacing.rtf = *o.realtime_rtf;
  }
  if (o.lanes) {
    c.check_range("--lanes", *o.lanes, 1, kMaxLanes);
    t.dds.lanes = *o.lanes;
  }
  if (o.trace_every) {
    c.check_at_least("--trace-every", *o.trace_every, 1);
    t.trace_every = *o.trace_every;
  }
  if (o.realtime_rtf && !(realtime_wall_s(t.episode, *o.realtime_rtf) <= kMaxRealtimeWallS))
    c.fail("--rtf", kRealtimeWallBound,
           rtf_text(*o.realtime_rtf, realtime_wall_s(t.episode, *o.realtime_rtf)));
  validate(t, use);
  s = std::move(t);
}

}  // namespace fjr
