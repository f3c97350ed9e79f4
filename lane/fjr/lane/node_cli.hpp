#pragma once
// The one command-line parser of the node programs (fjr-plant, fjr-reference, fjr-controller,
// fjr-optimizer), on CLI11 as `fjr` itself: the shared DDS flags and the error rule (a bad
// flag is one line on stderr naming it, exit code 2; --help prints the usage, exit code 0).
#include <CLI/CLI.hpp>
#include <string>

#include "fjr/dds/dds.hpp"

namespace fjr {

// --domain D, --profile FILE[#NAME], --transport shm+udp|udp|shm,
// --data-sharing/--no-data-sharing, --reliable-loop, --security DIR (unless !with_security),
// --drop-data-percent P (a test hook: not in --help), bound to `dds`.
// Also the network flags --interface IP, --peer IP (repeatable or comma-separated),
// --discovery-server IP:PORT, --no-multicast, --max-participants-per-host N (dds.network).
void add_dds_flags(CLI::App& app, DdsOptions& dds, bool with_security = true);
// After parsing: a flag the profile makes meaningless (--transport with --profile) or network
// settings that cannot work (network_options_problem); "" if none. Callers exit with code 2.
std::string dds_flags_problem(const CLI::App& app, const DdsOptions& dds);

// --scope ID (lane_identity.hpp's valid_scope), bound to `scope`; set by launchers, so not in
// --help.
void add_scope_flag(CLI::App& app, std::string& scope);
// Checks a GUID prefix flag: 24 hex digits.
CLI::Validator guid_prefix_validator();

// Parses argv into `app`, with --version and the defaults shown in --help. Returns -1 when the
// program goes on, else its exit code: 0 after --help or --version (on stdout), 2 after
// "PROG: command line: WHAT" on stderr.
int parse_command_line(CLI::App& app, int argc, char** argv, const std::string& prog);

}  // namespace fjr
