#include "fjr/config/sweep.hpp"

#include <yaml-cpp/yaml.h>

#include <cctype>

#include "fjr/core/input_error.hpp"
#include "fjr/core/text.hpp"

namespace fjr {

namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : s) {
    if (ch == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  out.push_back(cur);
  return out;
}

std::string trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

}  // namespace

SweepAxis parse_sweep_axis(const std::string& flag) {
  const auto eq = flag.find('=');
  const std::string shown = "\"" + safe_text(flag) + "\"";
  if (eq == std::string::npos)
    throw InputError("--vary", "--vary", "KEY=V1,V2,... (a scenario key and its values)", shown);
  SweepAxis a;
  a.key = trimmed(flag.substr(0, eq));
  if (a.key.empty() || a.key.front() == '.' || a.key.back() == '.')
    throw InputError("--vary", "--vary", "a dotted scenario key before '='", shown);
  for (const char* fixed : {"dds", "pacing", "name"})
    if (a.key == fixed || a.key.rfind(std::string(fixed) + ".", 0) == 0)
      throw InputError("--vary", "--vary",
                       "a key of the episode (the lanes and the pacing are the sweep's own)",
                       shown);
  for (const std::string& v : split(flag.substr(eq + 1), ',')) {
    if (trimmed(v).empty())
      throw InputError("--vary", "--vary " + a.key, "a comma-separated list of values", shown);
    a.values.push_back(trimmed(v));
  }
  return a;
}

std::vector<std::vector<std::string>> sweep_points(const std::vector<SweepAxis>& axes, bool zip) {
  if (zip) {
    std::vector<std::vector<std::string>> pts;
    std::string lengths;
    for (const SweepAxis& a : axes)
      lengths += (lengths.empty() ? "" : ", ") + a.key + ": " + std::to_string(a.values.size());
    for (const SweepAxis& a : axes)
      if (a.values.size() != axes.front().values.size())
        throw InputError("command line", "--zip", "--vary lists of one length", lengths);
    for (std::size_t i = 0; !axes.empty() && i < axes.front().values.size(); ++i) {
      pts.emplace_back();
      for (const SweepAxis& a : axes) pts.back().push_back(a.values[i]);
    }
    return pts;
  }
  std::vector<std::vector<std::string>> pts{{}};
  for (const SweepAxis& a : axes) {
    std::vector<std::vector<std::string>> next;
    for (const auto& p : pts)
      for (const std::string& v : a.values) {
        next.push_back(p);
        next.back().push_back(v);
      }
    pts = std::move(next);
  }
  return pts;
}

std::string yaml_with(const std::string& yaml_text, const std::vector<SweepAxis>& axes,
                      const std::vector<std::string>& point, const std::string& where) {
  YAML::Node root = YAML::Load(yaml_text);
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  for (std::size_t a = 0; a < axes.size(); ++a) {
    const std::vector<std::string> parts = split(axes[a].key, '.');
    YAML::Node n = root;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      if (!n.IsMap())
        throw InputError(where, axes[a].key, "a key whose parents are mappings",
                         "'" + parts[i] + "' inside a value that is not one");
      YAML::Node child = n[parts[i]];
      if (!child.IsDefined() || child.IsNull()) {
        n[parts[i]] = YAML::Node(YAML::NodeType::Map);
        child = n[parts[i]];
      }
      n.reset(child);
    }
    if (!n.IsMap())
      throw InputError(where, axes[a].key, "a key whose parents are mappings", "a scalar parent");
    n[parts.back()] = YAML::Load(point[a]);
  }
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << root;
  return out.c_str();
}

std::string point_text(const std::vector<SweepAxis>& axes, const std::vector<std::string>& point) {
  std::string s;
  for (std::size_t a = 0; a < axes.size(); ++a) s += (a ? ", " : "") + axes[a].key + "=" + point[a];
  return s;
}

Scenario sweep_scenario(const std::string& yaml_text, const std::string& path,
                        const std::vector<SweepAxis>& axes, const std::vector<std::string>& point,
                        Use use) {
  const std::string where = path + " [" + point_text(axes, point) + "]";
  Scenario s;
  try {
    s = parse_scenario(yaml_with(yaml_text, axes, point, where), where, use);
  } catch (const YAML::Exception& e) {
    throw InputError(one_line(where + ": cannot set the point's keys: " + e.msg));
  } catch (const InputError& e) {
    // Lines and columns are of the text with the point's values, not of the file: drop them.
    std::string m = e.what();
    if (m.rfind(where + ":", 0) == 0) {
      std::size_t i = where.size() + 1;
      while (i < m.size() && (std::isdigit(static_cast<unsigned char>(m[i])) || m[i] == ':')) ++i;
      if (i > where.size() + 1) m = where + ": " + m.substr(i + (i < m.size() && m[i] == ' '));
    }
    throw InputError(m);
  }
  s.path = path;
  return s;
}

}  // namespace fjr
