// The result contract writers: summary.json keys, J null for a diverged member, the trace CSV
// with 17 significant digits that parse back to the same doubles, exit codes, the table.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "fjr/core/exit_codes.hpp"
#include "fjr/runtime/output.hpp"

namespace fs = std::filesystem;
using namespace fjr;

namespace {

fs::path scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("fjr_test_output_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

struct ScratchCleaner : ::testing::Environment {
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(scratch(), ec);
  }
};
const auto* const kCleaner = ::testing::AddGlobalTestEnvironment(new ScratchCleaner);

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

SummaryInfo two_members() {
  SummaryInfo info;
  info.mode = "in-process";
  info.h_s = 0.001;
  info.steps = 7000;
  info.hold = Hold::zoh;
  info.wall_s = 0.8;
  info.scenario = "paper_r10";
  MemberSpec a;
  a.gains = {3.28, -703.66, 1416.4, 25.2};
  a.seed = 1;
  MemberSpec b;
  b.gains = {3.28, -800, 1416.4, 25.2};
  b.seed = 2;
  b.plant = PlantParams{30, 0.8, 0.004, 0.031, 1};
  info.specs = {a, b};
  MemberResult ok;
  ok.J = 5.616083127005456;
  ok.J_e = 1.3862203067513297;
  ok.int_du2 = 0.4229862820254126;
  ok.u0 = 1.2408373652480702;
  ok.tube_s = {1.6062692899511093, 1.7501149701678544, 1.6549299898154821, 0.5164430282733534};
  ok.max_e_after = {1e-5, 2e-5, 3e-5, 4e-5};
  MemberResult bad;
  bad.status = Status::diverged;
  bad.reason = "plant state diverged";
  bad.J = std::numeric_limits<double>::quiet_NaN();
  bad.J_e = std::numeric_limits<double>::infinity();
  bad.u0 = 1.25;
  bad.diverged_step = 1234;
  info.results = {ok, bad};
  info.status = overall_status(info.results);
  return info;
}

// Significant digits of a "%.17g" field: the mantissa's digits without leading zeros.
int significant_digits(const std::string& field) {
  std::string mant = field.substr(0, field.find_first_of("eE"));
  std::string digits;
  for (char c : mant)
    if (c >= '0' && c <= '9') digits += c;
  const auto first = digits.find_first_not_of('0');
  return first == std::string::npos ? 0 : static_cast<int>(digits.size() - first);
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string item;
  while (std::getline(s, item, sep)) out.push_back(item);
  return out;
}

}  // namespace

TEST(Output, SummaryJsonHasTheContractKeys) {
  SummaryInfo info = two_members();
  info.optimizer = nlohmann::json{{"algorithm", "LD_LBFGS"},
                                  {"evaluations", 12},
                                  {"episodes", 3},
                                  {"best_gains", {1, 2, 3, 4}},
                                  {"best_J", 5.2}};
  const fs::path p = scratch() / "summary.json";
  write_summary_json(p.string(), info);
  const auto j = nlohmann::json::parse(slurp(p));
  for (const char* k :
       {"mode", "h_s", "steps", "hold", "status", "wall_s", "version", "members", "optimizer"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["mode"], "in-process");
  EXPECT_EQ(j["h_s"].get<double>(), 0.001);
  EXPECT_EQ(j["steps"].get<std::int64_t>(), 7000);
  EXPECT_EQ(j["hold"], "zoh");
  EXPECT_EQ(j["status"], "diverged");
  EXPECT_EQ(j["version"], kVersion);
  EXPECT_EQ(j["scenario"], "paper_r10");
  EXPECT_EQ(j["optimizer"]["best_J"].get<double>(), 5.2);
  ASSERT_EQ(j["members"].size(), 2u);
  const auto& m = j["members"][0];
  for (const char* k :
       {"gains", "seed", "status", "J", "J_e", "int_du2", "u0", "tube_s", "max_e_after"})
    EXPECT_TRUE(m.contains(k)) << k;
  for (const char* k : {"e1", "e2", "e3", "e4"}) {
    EXPECT_TRUE(m["tube_s"].contains(k)) << k;
    EXPECT_TRUE(m["max_e_after"].contains(k)) << k;
  }
  EXPECT_EQ(m["status"], "ok");
  EXPECT_FALSE(m.contains("reason"));
  // Full precision: the doubles read back bit for bit.
  EXPECT_EQ(m["J"].get<double>(), 5.616083127005456);
  EXPECT_EQ(m["J_e"].get<double>(), 1.3862203067513297);
  EXPECT_EQ(m["u0"].get<double>(), 1.2408373652480702);
  EXPECT_EQ(m["tube_s"]["e2"].get<double>(), 1.7501149701678544);
  EXPECT_EQ(m["gains"].get<std::vector<double>>(),
            (std::vector<double>{3.28, -703.66, 1416.4, 25.2}));
  EXPECT_EQ(m["seed"].get<std::uint64_t>(), 1u);
}

TEST(Output, DivergedMemberHasNullJAndAReason) {
  const auto j = summary_json(two_members());
  const auto& m = j["members"][1];
  EXPECT_EQ(m["status"], "diverged");
  EXPECT_TRUE(m["J"].is_null());
  EXPECT_TRUE(m["J_e"].is_null());
  EXPECT_EQ(m["reason"], "plant state diverged");
  EXPECT_EQ(m["diverged_step"].get<std::int64_t>(), 1234);
  EXPECT_EQ(m["u0"].get<double>(), 1.25);
  EXPECT_EQ(m["plant"]["k"].get<double>(), 30.0);
  // The file itself is valid JSON (no NaN tokens).
  const std::string text = j.dump();
  EXPECT_EQ(text.find("NaN"), std::string::npos);
  EXPECT_EQ(text.find("nan"), std::string::npos);
}

TEST(Output, NonFiniteJOfAnOkMemberIsNullWithReason) {
  SummaryInfo info = two_members();
  info.results[0].J = std::numeric_limits<double>::infinity();
  const auto j = summary_json(info);
  EXPECT_TRUE(j["members"][0]["J"].is_null());
  EXPECT_FALSE(j["members"][0]["reason"].get<std::string>().empty());
}

TEST(Output, MemberWithoutResult) {
  SummaryInfo info = two_members();
  info.results.resize(1);
  info.status = Status::peer_lost;
  const auto j = summary_json(info);
  ASSERT_EQ(j["members"].size(), 2u);
  EXPECT_EQ(j["members"][1]["status"], "peer_lost");
  EXPECT_TRUE(j["members"][1]["J"].is_null());
  EXPECT_TRUE(j["members"][1].contains("reason"));
}

TEST(Output, ExitCodesAreDistinctPerMeaning) {
  namespace ec = exit_code;
  EXPECT_EQ(ec::of(Status::ok), 0);
  EXPECT_EQ(ec::of(Status::invalid_input), 2);
  EXPECT_EQ(ec::of(Status::peer_lost), 3);
  EXPECT_EQ(ec::of(Status::timeout), 3);
  EXPECT_EQ(ec::of(Status::diverged), 4);
  EXPECT_EQ(ec::of(Status::deadline_missed), 5);
  // A forged or non-finite input is not a typo: its own code (it shared 2 with usage errors).
  EXPECT_EQ(ec::of(Status::rejected), 6);
  EXPECT_EQ(ec::internal_error, 1);
  EXPECT_EQ(ec::interrupted, 130);
  EXPECT_EQ(ec::interrupted_by(SIGTERM), 143);
  EXPECT_EQ(ec::interrupted_by(0), 130);
  // Every meaning has its own code.
  const int codes[] = {ec::ok,       ec::internal_error,  ec::usage,    ec::peer_lost,
                       ec::diverged, ec::deadline_missed, ec::rejected, ec::interrupted};
  for (std::size_t i = 0; i < std::size(codes); ++i) {
    EXPECT_TRUE(ec::known(codes[i])) << codes[i];
    for (std::size_t j = i + 1; j < std::size(codes); ++j) EXPECT_NE(codes[i], codes[j]);
  }
  EXPECT_FALSE(ec::known(7));
  EXPECT_FALSE(ec::known(127));
}

TEST(Output, OverallStatus) {
  std::vector<MemberResult> r(3);
  EXPECT_EQ(overall_status(r), Status::ok);
  r[1].status = Status::diverged;
  EXPECT_EQ(overall_status(r), Status::diverged);
  r[2].status = Status::timeout;
  EXPECT_EQ(overall_status(r), Status::timeout);
  EXPECT_EQ(overall_status({}), Status::ok);
}

TEST(Output, TraceCsvHasSeventeenDigitsThatParseBack) {
  const fs::path p = scratch() / "trace.csv";
  std::vector<TraceRow> rows;
  for (int k = 0; k < 50; ++k) {
    TraceRow r;
    r.step = k;
    r.t = static_cast<double>(k * 1'000'000) * 1e-9 + 0.1;  // e.g. 0.1 is 0.10000000000000001
    r.x = {1.0 / 3.0 + k, std::numbers::pi * (k + 1), -std::numbers::e / (k + 1),
           0.1 * (k + 1) + 1e-3};
    r.xd = std::sqrt(2.0) + k;
    r.e = {1e-300 / 3.0, -5e300 / 7.0, 2.0 / 3.0, std::numbers::ln2 * (k + 1)};
    r.u = 1.2408373652480702 + k * 0.7;
    r.uss = -1.1817443836670087 / (k + 3);
    rows.push_back(r);
  }
  {
    TraceCsvWriter w(p.string());
    for (const auto& r : rows) w.write(r);
    EXPECT_EQ(w.rows(), 50);
    w.close();
  }
  std::ifstream in(p);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "t,x1,x2,x3,x4,x_d,e1,e2,e3,e4,u,u_ss");
  std::size_t n = 0;
  int seventeen = 0;
  while (std::getline(in, line)) {
    ASSERT_LT(n, rows.size());
    const auto f = split(line, ',');
    ASSERT_EQ(f.size(), 12u) << line;
    const TraceRow& r = rows[n];
    const double want[12] = {r.t,    r.x[0], r.x[1], r.x[2], r.x[3], r.xd,
                             r.e[0], r.e[1], r.e[2], r.e[3], r.u,    r.uss};
    for (int i = 0; i < 12; ++i) {
      EXPECT_EQ(std::strtod(f[i].c_str(), nullptr), want[i]) << f[i];
      EXPECT_LE(significant_digits(f[i]), 17) << f[i];
      seventeen += significant_digits(f[i]) == 17;
    }
    ++n;
  }
  EXPECT_EQ(n, rows.size());
  // %.17g prints 17 digits unless trailing zeros are dropped: most of these values need all 17.
  EXPECT_GT(seventeen, 12 * 50 / 2);
  // Values known to need 17 digits.
  const auto first = split(slurp(p).substr(slurp(p).find('\n') + 1), ',');
  EXPECT_EQ(first[0], "0.10000000000000001");
  EXPECT_EQ(significant_digits(first[1]), 17) << first[1];  // 1/3
  EXPECT_EQ(significant_digits(first[2]), 17) << first[2];  // pi
}

TEST(Output, TraceCsvUnwritablePathThrows) {
  EXPECT_THROW(TraceCsvWriter("/nonexistent_dir_fjr/trace.csv"), std::runtime_error);
}

TEST(Output, SummaryTableIsAligned) {
  const SummaryInfo info = two_members();
  std::ostringstream os;
  print_summary_table(os, info.specs, info.results);
  const std::string t = os.str();
  for (const char* k : {"member", "status", "J", "J_e", "int_du2", "u0", "tube_e1", "tube_e4",
                        "diverged", "5.61608312701", "plant state diverged"})
    EXPECT_NE(t.find(k), std::string::npos) << k << "\n" << t;
  // The header, the rule and the member rows have the same width.
  const auto lines = split(t, '\n');
  ASSERT_GE(lines.size(), 4u);
  EXPECT_EQ(lines[1].size(), lines[0].size());
  EXPECT_EQ(lines[2].size(), lines[0].size());
  EXPECT_EQ(lines[3].size(), lines[0].size());
}

TEST(Output, WriteTextFile) {
  const fs::path p = scratch() / "scenario.resolved.yaml";
  write_text_file(p.string(), "name: x\n");
  EXPECT_EQ(slurp(p), "name: x\n");
  EXPECT_FALSE(fs::exists(p.string() + ".tmp"));
  EXPECT_THROW(write_text_file("/nonexistent_dir_fjr/x.yaml", "x"), std::runtime_error);
}
