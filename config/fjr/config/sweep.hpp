#pragma once
// `fjr sweep`: the grid of a parameter study. Each axis is one scenario key and its values
// (--vary KEY=V1,V2,...); a point is one value of every axis, and its scenario is the scenario
// file with those keys set, parsed and validated as a file of its own would be (so a point's
// scenario is exactly what `fjr run` of a file with those values reads).
#include <string>
#include <vector>

#include "fjr/config/parse.hpp"
#include "fjr/config/scenario.hpp"

namespace fjr {

struct SweepAxis {
  std::string key;                  // dotted scenario key: disturbances.delay.steps
  std::vector<std::string> values;  // YAML scalars as typed: 0, 0.05, [1, 2, 3, 4] is not one
};

// "KEY=V1,V2,..." -> an axis; InputError (naming --vary) on a missing '=', an empty key or value,
// a key under dds. or pacing. (the lanes are the sweep's, not a point's).
SweepAxis parse_sweep_axis(const std::string& flag);

// The points of the grid, the first axis slowest: point[i][a] is axis a's value at point i.
// zip (--zip): the i-th values of every axis make point i instead (paired lists; InputError
// naming --zip and every axis' length when they differ).
std::vector<std::vector<std::string>> sweep_points(const std::vector<SweepAxis>& axes,
                                                   bool zip = false);

// The YAML text with each key of `axes` set to the point's value (maps created as needed).
// InputError when a key's parent is not a mapping.
std::string yaml_with(const std::string& yaml_text, const std::vector<SweepAxis>& axes,
                      const std::vector<std::string>& point, const std::string& where);

// The scenario of one point: the file's text with the point's values, parsed with `use`; errors
// name the file and the point ("FILE [KEY=V, ...]: key ...").
Scenario sweep_scenario(const std::string& yaml_text, const std::string& path,
                        const std::vector<SweepAxis>& axes, const std::vector<std::string>& point,
                        Use use);

// "KEY=V, KEY2=V2" of a point.
std::string point_text(const std::vector<SweepAxis>& axes, const std::vector<std::string>& point);

}  // namespace fjr
