#include "fjr/fmi/start_values.hpp"

#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace fjr::fmi {

std::string start_values_text(FmuRole role, const EpisodeSpec& spec, const std::string& token) {
  const Shape shape = Shape::of(spec);
  std::ostringstream o;
  o << "fjr-fmu 1\nrole " << to_string(role) << "\ntoken " << token << "\nnodes " << shape.nodes
    << "\nkind " << static_cast<int>(shape.kind) << "\nterms " << shape.terms << "\n";
  char buf[64];
  for (const Variable& v : variables(role, shape)) {
    if (!v.set) continue;  // parameters and constants
    std::snprintf(buf, sizeof buf, "%u %.17g\n", v.vr, v.get(spec));
    o << buf;
  }
  return o.str();
}

namespace {
[[noreturn]] void bad(int line, const std::string& what) {
  throw std::runtime_error(std::string(kStartFile) + ":" + std::to_string(line) + ": " + what);
}
}  // namespace

StartValues parse_start_values(const std::string& text) {
  std::istringstream in(text);
  StartValues sv;
  std::string key, word;
  int line = 0;
  auto header = [&](const char* want) {
    ++line;
    if (!(in >> key >> word) || key != want) bad(line, std::string("expected '") + want + " ...'");
    return word;
  };
  if (header("fjr-fmu") != "1") bad(line, "unknown format version " + word);
  const std::string role = header("role");
  if (role != "controller" && role != "plant") bad(line, "unknown role " + role);
  sv.role = role == "plant" ? FmuRole::plant : FmuRole::controller;
  sv.token = header("token");
  try {
    sv.shape.nodes = std::stoi(header("nodes"));
    sv.shape.kind = static_cast<ReferenceKind>(std::stoi(header("kind")));
    sv.shape.terms = std::stoul(header("terms"));
  } catch (const std::logic_error&) {
    bad(line, "not a number: " + word);
  }
  if (sv.shape.nodes < 1 || sv.shape.nodes > kMaxNodes) bad(line, "nodes outside 1..8");
  if (sv.shape.terms > 64) bad(line, "more than 64 sine terms");
  sv.spec = sv.shape.blank();
  const std::vector<Variable> vars = variables(sv.role, sv.shape);
  unsigned vr = 0;
  double value = 0.0;
  while (in >> vr >> value) {
    ++line;
    if (vr >= vars.size() || !vars[vr].set) bad(line, "no parameter with value reference " + word);
    vars[vr].set(sv.spec, value);
  }
  if (!in.eof()) bad(line + 1, "expected '<value reference> <value>'");
  return sv;
}

}  // namespace fjr::fmi
