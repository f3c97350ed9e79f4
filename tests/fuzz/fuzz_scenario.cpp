// Fuzz target for the scenario parser (issue 5, "Bad input").
//
// fjr::parse_scenario must either accept the text or throw fjr::InputError with a one-line
// message that names the source ("fuzz"); anything else (another exception, a crash, a hang) is
// a bug. An accepted scenario must also survive its resolved form: resolved_yaml() parses back
// and resolves to the same text (scenarios/README.md, "The resolved file").
//
// Built two ways (tests/fuzz/CMakeLists.txt): linked with fuzz_driver.cpp (a generated corpus,
// ctest FuzzScenarioParser, no libFuzzer needed) and, with -DFJR_FUZZ_LIBFUZZER=ON and clang,
// as a libFuzzer binary.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "fjr/config/parse.hpp"
#include "fjr/config/resolved.hpp"

namespace {

constexpr const char* kWhere = "fuzz";

[[noreturn]] void die(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_scenario: %s: %s\n", what, detail.c_str());
  std::fflush(stderr);
  std::abort();
}

// The message contract of InputError: one line that starts with the source name.
void check_message(const fjr::InputError& e) {
  const std::string m = e.what();
  if (m.empty()) die("empty InputError message", "");
  if (m.find('\n') != std::string::npos || m.find('\r') != std::string::npos)
    die("InputError message spans several lines", m);
  if (m.rfind(kWhere, 0) != 0) die("InputError message does not name the source", m);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  fjr::Scenario s;
  try {
    s = fjr::parse_scenario(text, kWhere);
  } catch (const fjr::InputError& e) {
    check_message(e);
    return 0;  // rejected with a proper message: fine
  } catch (const std::exception& e) {
    die("parse_scenario threw something other than fjr::InputError", e.what());
  } catch (...) {
    die("parse_scenario threw a non-std exception", "");
  }

  // Accepted: the resolved form must read back as the same scenario.
  std::string first, second;
  try {
    first = fjr::resolved_yaml(s);
    const fjr::Scenario back = fjr::parse_scenario(first, kWhere);
    second = fjr::resolved_yaml(back);
  } catch (const fjr::InputError& e) {
    die("the resolved form of an accepted scenario is rejected",
        std::string(e.what()) + "\n--- resolved ---\n" + first);
  } catch (const std::exception& e) {
    die("resolving an accepted scenario threw", e.what());
  } catch (...) {
    die("resolving an accepted scenario threw a non-std exception", "");
  }
  if (first != second)
    die("the resolved form does not resolve to itself",
        "\n--- first ---\n" + first + "--- second ---\n" + second);
  return 0;
}
