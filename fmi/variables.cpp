#include "fjr/fmi/variables.hpp"

#include <cmath>
#include <stdexcept>

namespace fjr::fmi {

const char* to_string(FmuRole r) {
  return r == FmuRole::controller ? "controller" : "plant";
}

const char* to_string(Causality c) {
  switch (c) {
    case Causality::independent:
      return "independent";
    case Causality::input:
      return "input";
    case Causality::output:
      return "output";
    case Causality::parameter:
      return "parameter";
    case Causality::local:
      return "local";
  }
  return "local";
}

const char* to_string(Variability v) {
  switch (v) {
    case Variability::constant:
      return "constant";
    case Variability::fixed:
      return "fixed";
    case Variability::continuous:
      return "continuous";
  }
  return "continuous";
}

const char* Variable::initial() const {
  if (causality == Causality::parameter || variability == Variability::constant) return "exact";
  if (causality == Causality::output) return "calculated";
  return nullptr;
}

bool Variable::has_start() const {
  return causality == Causality::input || causality == Causality::parameter ||
         variability == Variability::constant;
}

Shape Shape::of(const EpisodeSpec& s) {
  return {s.nodes, s.reference.kind, s.reference.terms.size()};
}

EpisodeSpec Shape::blank() const {
  EpisodeSpec s;
  s.nodes = nodes;
  s.reference.kind = kind;
  s.reference.terms.resize(kind == ReferenceKind::sines ? terms : 0);
  return s;
}

namespace {

class Table {
 public:
  std::vector<Variable> vars;
  // An input (start value get(spec), or 0), an output or the independent variable.
  void io(std::string name, Causality c, std::string unit, std::string what,
          std::function<double(const EpisodeSpec&)> get = {}) {
    add({std::move(name),
         0,
         c,
         Variability::continuous,
         std::move(unit),
         std::move(what),
         std::move(get),
         {}});
  }
  // A parameter (fixed) or constant that is a double field of the spec.
  template <class F>
  void param(std::string name, std::string unit, std::string what, F field) {
    Variable x{std::move(name),
               0,
               Causality::parameter,
               Variability::fixed,
               std::move(unit),
               std::move(what),
               {},
               {}};
    x.get = [field](const EpisodeSpec& s) { return field(const_cast<EpisodeSpec&>(s)); };
    x.set = [field](EpisodeSpec& s, double value) { field(s) = value; };
    add(std::move(x));
  }
  // A structural constant (local): it fixes the table's shape, so it cannot be set.
  void constant(std::string name, std::string what, std::function<double(const EpisodeSpec&)> get,
                std::function<void(EpisodeSpec&, double)> set) {
    add({std::move(name), 0, Causality::local, Variability::constant, "", std::move(what),
         std::move(get), std::move(set)});
  }
  // A time parameter: integer nanoseconds in the spec, seconds in the FMU.
  template <class F>
  void time_param(std::string name, std::string what, F field) {
    Variable x{
        std::move(name), 0, Causality::parameter, Variability::fixed, "s", std::move(what), {}, {}};
    x.get = [field](const EpisodeSpec& s) {
      return static_cast<double>(field(const_cast<EpisodeSpec&>(s))) * 1e-9;
    };
    x.set = [field](EpisodeSpec& s, double v) { field(s) = std::llround(v * 1e9); };
    add(std::move(x));
  }

 private:
  void add(Variable v) {
    v.vr = static_cast<std::uint32_t>(vars.size());
    vars.push_back(std::move(v));
  }
};

const char* kState[4] = {"link angle", "link velocity", "motor angle", "motor velocity"};
const char* kStateUnit[4] = {"rad", "rad/s", "rad", "rad/s"};

// k, Mgl, Jm, I, gravity_sign of `p` under `prefix`.
template <class P>
void model_params(Table& t, const std::string& prefix, P p, const std::string& whose) {
  t.param(prefix + "k", "N.m/rad", whose + " joint stiffness k",
          [p](EpisodeSpec& s) -> double& { return p(s).k; });
  t.param(prefix + "Mgl", "N.m", whose + " gravity torque Mgl",
          [p](EpisodeSpec& s) -> double& { return p(s).Mgl; });
  t.param(prefix + "Jm", "kg.m2", whose + " motor inertia Jm",
          [p](EpisodeSpec& s) -> double& { return p(s).Jm; });
  t.param(prefix + "I", "kg.m2", whose + " link inertia I",
          [p](EpisodeSpec& s) -> double& { return p(s).I; });
  t.param(prefix + "gravity_sign", "", whose + " sign s of nu2 = s Mgl/I",
          [p](EpisodeSpec& s) -> double& { return p(s).gravity_sign; });
}

void reference_params(Table& t, const Shape& shape) {
  t.constant(
      "reference.kind", "0 paper, 1 sines, 2 rest_to_rest",
      [](const EpisodeSpec& s) { return static_cast<double>(s.reference.kind); },
      [](EpisodeSpec& s, double v) {
        s.reference.kind = static_cast<ReferenceKind>(std::lround(v));
      });
  if (shape.kind == ReferenceKind::sines) {
    t.param("reference.offset", "rad", "x_d offset",
            [](EpisodeSpec& s) -> double& { return s.reference.offset; });
    for (std::size_t i = 0; i < shape.terms; ++i) {
      const std::string p = "reference.term" + std::to_string(i + 1) + ".";
      t.param(p + "amplitude", "rad", "x_d += amplitude sin(omega t + phase)",
              [i](EpisodeSpec& s) -> double& { return s.reference.terms[i].amplitude; });
      t.param(p + "omega", "rad/s", "its angular frequency",
              [i](EpisodeSpec& s) -> double& { return s.reference.terms[i].omega; });
      t.param(p + "phase", "rad", "its phase",
              [i](EpisodeSpec& s) -> double& { return s.reference.terms[i].phase; });
    }
  } else if (shape.kind == ReferenceKind::rest_to_rest) {
    t.param("reference.from", "rad", "start angle",
            [](EpisodeSpec& s) -> double& { return s.reference.from; });
    t.param("reference.to", "rad", "end angle",
            [](EpisodeSpec& s) -> double& { return s.reference.to; });
    t.time_param("reference.start", "start of the move",
                 [](EpisodeSpec& s) -> std::int64_t& { return s.reference.start_ns; });
    t.time_param("reference.duration", "duration of the move",
                 [](EpisodeSpec& s) -> std::int64_t& { return s.reference.duration_ns; });
  }
}

void controller_table(Table& t, const Shape& shape) {
  for (int i = 0; i < 4; ++i)
    t.io("x" + std::to_string(i + 1), Causality::input, kStateUnit[i],
         std::string("measured ") + kState[i],
         [i](const EpisodeSpec& s) { return s.x0[static_cast<std::size_t>(i)]; });
  t.io("u", Causality::output, "N.m", "motor torque of the law (7) at the inputs");
  t.io("u_ss", Causality::output, "N.m", "steady-state input u_ss on the reference");
  for (int i = 0; i < 4; ++i)
    t.io("e" + std::to_string(i + 1), Causality::output, "",
         "error coordinate e" + std::to_string(i + 1) + " of (2)-(5)");
  for (std::size_t i = 0; i < 4; ++i)
    t.param("lambda" + std::to_string(i + 1), "", "gain of the law (7)",
            [i](EpisodeSpec& s) -> double& { return s.members[0].gains[i]; });
  model_params(
      t, "model.", [](EpisodeSpec& s) -> PlantParams& { return s.model; }, "model:");
  t.time_param("h", "communication step the FMU must be stepped with",
               [](EpisodeSpec& s) -> std::int64_t& { return s.h_ns; });
  reference_params(t, shape);
}

void plant_table(Table& t, const Shape& shape) {
  t.io("u", Causality::input, "N.m", "motor torque, held over the step");
  t.io("tau_motor", Causality::input, "N.m", "disturbance torque added to u, held");
  t.io("tau_link", Causality::input, "N.m", "disturbance torque on the link, held");
  for (int i = 0; i < 4; ++i)
    t.io("x" + std::to_string(i + 1), Causality::output, kStateUnit[i], kState[i]);
  for (int j = 1; j <= shape.nodes; ++j)
    for (int i = 1; i <= 4; ++i)
      t.io(node_output_name(j, i), Causality::output, kStateUnit[i - 1],
           "x" + std::to_string(i) + " at Gauss-Legendre node " + std::to_string(j) +
               " of the last step");
  model_params(
      t, "", [](EpisodeSpec& s) -> PlantParams& { return s.plant; }, "plant:");
  for (std::size_t i = 0; i < 4; ++i)
    t.param("x0_" + std::to_string(i + 1), kStateUnit[i], "initial state",
            [i](EpisodeSpec& s) -> double& { return s.x0[i]; });
  t.param("max_substep", "s", "longest RK4 substep inside a step",
          [](EpisodeSpec& s) -> double& { return s.max_substep_s; });
  t.time_param("h", "communication step the FMU must be stepped with",
               [](EpisodeSpec& s) -> std::int64_t& { return s.h_ns; });
  t.constant(
      "nodes", "Gauss-Legendre nodes per step (the RK4 sequence is cut at them)",
      [](const EpisodeSpec& s) { return static_cast<double>(s.nodes); },
      [](EpisodeSpec& s, double v) { s.nodes = static_cast<int>(std::lround(v)); });
}

}  // namespace

std::string node_output_name(int j, int i) {
  return "node" + std::to_string(j) + ".x" + std::to_string(i);
}

std::vector<Variable> variables(FmuRole role, const Shape& shape) {
  Table t;
  t.io("time", Causality::independent, "s", "simulation time");
  if (role == FmuRole::controller)
    controller_table(t, shape);
  else
    plant_table(t, shape);
  return std::move(t.vars);
}

std::uint32_t vr_of(const std::vector<Variable>& vars, const std::string& name) {
  for (const Variable& v : vars)
    if (v.name == name) return v.vr;
  throw std::out_of_range("no variable named '" + name + "'");
}

}  // namespace fjr::fmi
