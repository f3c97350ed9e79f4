#include "fjr/fmi/master.hpp"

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

}  // namespace fjr::fmi
