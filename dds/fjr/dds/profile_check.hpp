#pragma once
// A Fast DDS XML profile given by the user (dds.profile, --profile FILE[#NAME]) is checked
// before anything starts: a file that Fast DDS would refuse is an input error (exit code 2)
// that says why, not a node that fails later with nothing logged.
#include <string>

namespace fjr {

// Empty when Fast DDS loads FILE and, for FILE#NAME, FILE has a participant profile NAME;
// otherwise why not, in one line: "cannot read it: ...", "not a text file: byte 0x00 at byte 8",
// "not XML: ...", "not a Fast DDS profile file: its root element is <x>, not <dds> or
// <profiles>", "Fast DDS refused it: <its parser's message>", "no participant profile named
// 'NAME' in it". The profile stays loaded in this process's Fast DDS (as a participant made
// with it would load it anyway). Fast DDS's log is reset to its default consumer afterwards: a
// <log> section of the profile does not apply in the process that checked it (the nodes load
// the file themselves).
std::string profile_problem(const std::string& profile);

}  // namespace fjr
