#include "fjr/fmi/master.hpp"

#include <memory>
#include <string>
#include <vector>

#include "fjr/fmi/variables.hpp"

namespace fjr::fmi {

namespace {
std::vector<std::uint32_t> vrs(const Fmu& f, const std::vector<std::string>& names) {
  std::vector<std::uint32_t> out;
  for (const std::string& n : names) out.push_back(f.vr(n));
  return out;
}
}  // namespace

void run_pair(const Fmu& controller, const Fmu& plant, std::int64_t h_ns, std::int64_t steps,
              const std::function<void(const PairStep&)>& on_step) {
  const auto cx = vrs(controller, {"x1", "x2", "x3", "x4"});
  const auto cy = vrs(controller, {"u", "u_ss", "e1", "e2", "e3", "e4"});
  const auto px = vrs(plant, {"x1", "x2", "x3", "x4"});
  const std::uint32_t pu = plant.vr("u");
  std::vector<std::uint32_t> pn;  // node<j>.x<i>, as many nodes as the plant has
  for (int j = 1; j <= kMaxNodes && plant.variables().count(node_output_name(j, 1)) != 0; ++j)
    for (int i = 1; i <= 4; ++i) pn.push_back(plant.vr(node_output_name(j, i)));
  const double h = static_cast<double>(h_ns) * 1e-9;
  const double T = static_cast<double>(steps * h_ns) * 1e-9;
  FmuInstance c(controller, "controller"), p(plant, "plant");
  c.begin_initialization(T);
  p.begin_initialization(T);
  c.end_initialization();
  p.end_initialization();
  PairStep s;
  s.n_nodes = static_cast<int>(pn.size() / 4);
  for (std::int64_t k = 0;; ++k) {
    s.k = k;
    for (std::size_t i = 0; i < 4; ++i) s.x[i] = p.get(px[i]);
    if (k > 0)
      for (std::size_t j = 0; j < pn.size(); ++j) s.nodes[j / 4][j % 4] = p.get(pn[j]);
    for (std::size_t i = 0; i < 4; ++i) c.set(cx[i], s.x[i]);
    s.u = c.get(cy[0]);
    s.u_ss = c.get(cy[1]);
    for (std::size_t i = 0; i < 4; ++i) s.e[i] = c.get(cy[2 + i]);
    on_step(s);
    if (k == steps) break;
    p.set(pu, s.u);
    const double t = static_cast<double>(k * h_ns) * 1e-9;  // t_k as TimeGrid computes it
    c.do_step(t, h);
    p.do_step(t, h);
  }
}

Connection parse_connection(const std::string& text, const std::vector<std::string>& names) {
  const auto eq = text.find('=');
  const auto side = [&](const std::string& t, std::size_t& fmu, std::string& var) {
    const auto dot = t.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == t.size())
      throw ConnectionError("--connect " + text + ": expected NAME.VARIABLE on both sides of '='");
    const std::string name = t.substr(0, dot);
    var = t.substr(dot + 1);
    for (fmu = 0; fmu < names.size(); ++fmu)
      if (names[fmu] == name) return;
    std::string all;
    for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
    throw ConnectionError("--connect " + text + ": no FMU named '" + name + "' (the FMUs: " + all +
                          ")");
  };
  if (eq == std::string::npos)
    throw ConnectionError("--connect " + text + ": expected FMU.OUTPUT=FMU.INPUT");
  Connection c;
  side(text.substr(0, eq), c.from, c.output);
  side(text.substr(eq + 1), c.to, c.input);
  return c;
}

void run_connected(const std::vector<const Fmu*>& fmus, const std::vector<std::string>& names,
                   const std::vector<Connection>& connections, std::int64_t h_ns,
                   std::int64_t steps, std::vector<std::string>& columns,
                   const std::function<void(std::int64_t, const std::vector<double>&)>& on_step) {
  const std::size_t n = fmus.size();
  // The traced outputs: every Float64 output of every FMU, by FMU then by name; the connections
  // as (column of the output, FMU, value reference of the input).
  std::vector<std::size_t> col_fmu;
  std::vector<std::uint32_t> col_vr;
  columns.clear();
  for (std::size_t f = 0; f < n; ++f)
    for (const auto& [name, v] : fmus[f]->variables())
      if (v.causality == "output") {
        columns.push_back(names[f] + "." + name);
        col_fmu.push_back(f);
        col_vr.push_back(fmus[f]->vr(name));
      }
  struct Wire {
    std::size_t column, to;
    std::uint32_t input;
  };
  std::vector<Wire> wires;
  for (const Connection& c : connections) {
    const std::string out = names[c.from] + "." + c.output;
    std::size_t col = 0;
    while (col < columns.size() && columns[col] != out) ++col;
    if (col == columns.size())
      throw ConnectionError("--connect: " + out + " is not a Float64 output of " + names[c.from]);
    const auto it = fmus[c.to]->variables().find(c.input);
    if (it == fmus[c.to]->variables().end() || it->second.causality != "input")
      throw ConnectionError("--connect: " + c.input + " is not an input of " + names[c.to]);
    wires.push_back({col, c.to, fmus[c.to]->vr(c.input)});
  }
  std::vector<std::unique_ptr<FmuInstance>> in;
  const double h = static_cast<double>(h_ns) * 1e-9;
  const double T = static_cast<double>(steps * h_ns) * 1e-9;
  for (std::size_t f = 0; f < n; ++f)
    in.push_back(std::make_unique<FmuInstance>(*fmus[f], names[f]));
  for (auto& i : in) i->begin_initialization(T);
  for (auto& i : in) i->end_initialization();
  std::vector<double> values(columns.size(), 0.0);
  std::vector<bool> read(columns.size(), false);
  const auto feed = [&](std::size_t f) {  // FMU f's inputs from the newest connected outputs
    for (const Wire& w : wires)
      if (w.to == f && read[w.column]) in[f]->set(w.input, values[w.column]);
  };
  for (std::int64_t k = 0;; ++k) {
    for (std::size_t f = 0; f < n; ++f) {
      feed(f);
      for (std::size_t c = 0; c < columns.size(); ++c)
        if (col_fmu[c] == f) {
          values[c] = in[f]->get(col_vr[c]);
          read[c] = true;
        }
    }
    on_step(k, values);
    if (k == steps) break;
    for (std::size_t f = 0; f < n; ++f) feed(f);
    const double t = static_cast<double>(k * h_ns) * 1e-9;  // t_k as TimeGrid computes it
    for (auto& i : in) i->do_step(t, h);
  }
}

}  // namespace fjr::fmi
