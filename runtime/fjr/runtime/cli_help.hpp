#pragma once
// What `--help` shows of every program's options (fjr and the node programs, lane/node_cli.cpp).
#include <CLI/CLI.hpp>
#include <string>

namespace fjr {

// Every option's default in --help ("--rtf FLOAT=1"), of `app` and its subcommands; not an
// empty list's "[]", nor over a description that states the default itself ("(default ...").
inline void show_defaults(CLI::App& app) {
  for (CLI::Option* o : app.get_options()) {
    if (o->get_description().find("(default") != std::string::npos) continue;
    o->capture_default_str();
    if (o->get_default_str() == "[]") o->default_str("");
  }
  for (CLI::App* sub : app.get_subcommands({})) show_defaults(*sub);
}

}  // namespace fjr
