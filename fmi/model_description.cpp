#include "fjr/fmi/model_description.hpp"

#include <cstdint>
#include <cstdio>
#include <set>
#include <sstream>

#include "fjr/core/text.hpp"
#include "fjr/core/version.hpp"

namespace fjr::fmi {

std::string model_identifier(FmuRole role) {
  return std::string("fjr_") + to_string(role);
}

namespace {

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// The attributes every version shares: name, valueReference, causality, variability, initial.
std::string common_attributes(const Variable& v) {
  std::string a = "name=\"" + xml_escape(v.name) + "\" valueReference=\"" + std::to_string(v.vr) +
                  "\" description=\"" + xml_escape(v.description) + "\" causality=\"" +
                  to_string(v.causality) + "\" variability=\"" + to_string(v.variability) + "\"";
  if (v.initial() != nullptr) a += std::string(" initial=\"") + v.initial() + "\"";
  return a;
}

std::string type_attributes(const Variable& v, const EpisodeSpec& spec) {
  std::string a;
  if (!v.unit.empty()) a += " unit=\"" + xml_escape(v.unit) + "\"";
  if (v.has_start()) {
    a += " start=\"" + num(v.get ? v.get(spec) : 0.0) + "\"";
  }
  return a;
}

// The inputs an output depends on directly at a communication point: the controller's law and
// error coordinates on x1..x4; nothing else has direct feedthrough.
std::vector<std::uint32_t> direct_inputs(const std::vector<Variable>& vars, const Variable& out) {
  std::vector<std::uint32_t> d;
  if (out.name == "u_ss" || out.name.rfind("x", 0) == 0 || out.name.rfind("node", 0) == 0) return d;
  for (const Variable& v : vars)
    if (v.causality == Causality::input) d.push_back(v.vr);
  return d;
}

std::string join(const std::vector<std::uint32_t>& xs, std::uint32_t plus) {
  std::string s;
  for (std::uint32_t x : xs) s += (s.empty() ? "" : " ") + std::to_string(x + plus);
  return s;
}

void header(std::ostringstream& o, const DescriptionInput& in, const std::string& token) {
  const bool v3 = in.fmi_version == 3;
  const std::string id = model_identifier(in.role);
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<fmiModelDescription fmiVersion=\"" << (v3 ? "3.0" : "2.0") << "\" modelName=\""
    << xml_escape(in.model_name + " (" + to_string(in.role) + ")") << "\" "
    << (v3 ? "instantiationToken" : "guid") << "=\"" << token << "\"\n  description=\""
    << (in.role == FmuRole::controller
            ? "fjr: the backstepping law (7) with its reference generator"
            : "fjr: the flexible-joint robot, eq. (1), fixed-step RK4 inside each step")
    << "\" generationTool=\"fjr " << kVersion << "\" variableNamingConvention=\"structured\""
    << (v3 ? "" : " numberOfEventIndicators=\"0\"") << ">\n";
  const char* state = v3 ? "FMUState" : "FMUstate";  // FMI 3 spells it with a capital S
  o << "  <CoSimulation modelIdentifier=\"" << id
    << "\" canHandleVariableCommunicationStepSize=\"false\" canGetAndSet" << state
    << "=\"false\" canSerialize" << state << "=\"false\"";
  if (v3)
    o << " hasEventMode=\"false\" providesIntermediateUpdate=\"false\"";
  else
    o << " canInterpolateInputs=\"false\" canRunAsynchronuously=\"false\"";
  o << "/>\n";
}

void units_and_experiment(std::ostringstream& o, const std::vector<Variable>& vars,
                          const EpisodeSpec& spec) {
  std::set<std::string> units;
  for (const Variable& v : vars)
    if (!v.unit.empty()) units.insert(v.unit);
  o << "  <UnitDefinitions>\n";
  for (const std::string& u : units) o << "    <Unit name=\"" << xml_escape(u) << "\"/>\n";
  o << "  </UnitDefinitions>\n";
  o << "  <DefaultExperiment startTime=\"0\" stopTime=\""
    << num(static_cast<double>(spec.steps * spec.h_ns) * 1e-9) << "\" stepSize=\"" << num(spec.h())
    << "\"/>\n";
}

}  // namespace

std::string model_description_xml(const DescriptionInput& in, const std::string& token) {
  const bool v3 = in.fmi_version == 3;
  const std::vector<Variable> vars = variables(in.role, Shape::of(in.spec));
  std::ostringstream o;
  header(o, in, token);
  units_and_experiment(o, vars, in.spec);
  o << "  <ModelVariables>\n";
  for (const Variable& v : vars) {
    if (v3)
      o << "    <Float64 " << common_attributes(v) << type_attributes(v, in.spec) << "/>\n";
    else
      o << "    <ScalarVariable " << common_attributes(v) << ">\n      <Real"
        << type_attributes(v, in.spec) << "/>\n    </ScalarVariable>\n";
  }
  o << "  </ModelVariables>\n  <ModelStructure>\n";
  // FMI 2: 1-based indices into ModelVariables (vr + 1); FMI 3: value references.
  const std::uint32_t plus = v3 ? 0 : 1;
  if (!v3) o << "    <Outputs>\n";
  for (const Variable& v : vars)
    if (v.causality == Causality::output)
      o << (v3 ? "    <Output valueReference=\"" : "      <Unknown index=\"") << v.vr + plus
        << "\" dependencies=\"" << join(direct_inputs(vars, v), plus) << "\"/>\n";
  if (!v3) o << "    </Outputs>\n    <InitialUnknowns>\n";
  for (const Variable& v : vars)
    if (v.causality == Causality::output)
      o << (v3 ? "    <InitialUnknown valueReference=\"" : "      <Unknown index=\"") << v.vr + plus
        << "\"/>\n";
  if (!v3) o << "    </InitialUnknowns>\n";
  o << "  </ModelStructure>\n</fmiModelDescription>\n";
  return o.str();
}

std::string description_token(const DescriptionInput& in) {
  const std::string text = model_description_xml(in, "");
  // Two FNV-1a 64-bit hashes (different offsets) of the text without its token.
  std::uint64_t a = 14695981039346656037ull, b = 1099511628211ull * 31ull;
  for (unsigned char c : text) {
    a = (a ^ c) * 1099511628211ull;
    b = (b ^ c) * 1099511628211ull;
  }
  char buf[48];
  std::snprintf(buf, sizeof buf, "{%08x-%04x-%04x-%04x-%012llx}", static_cast<unsigned>(a >> 32),
                static_cast<unsigned>((a >> 16) & 0xffff), static_cast<unsigned>(a & 0xffff),
                static_cast<unsigned>(b >> 48),
                static_cast<unsigned long long>(b & 0xffffffffffffull));
  return buf;
}

}  // namespace fjr::fmi
