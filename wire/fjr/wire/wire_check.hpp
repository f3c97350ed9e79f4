#pragma once
// The rules a decoded sample must keep before any fjr code sees it (the Reader in dds.hpp calls
// sample_defect on every sample; docs/wire.md, "Malformed samples"). Fast CDR checks neither
// the IDL's bounds of sequences and strings nor what a string holds, so a peer (or a stranger)
// can send 10,000 members or a host name of bytes ff fe. sample_defect returns nullptr for a
// sample that keeps them, else the rule it breaks; the Reader then drops the sample and counts
// it as malformed. What it does not check (enum values, sizes that depend on the episode) is
// for from_wire (wire_convert.hpp) and the roles, which count it too.
#include "fjr.h"

namespace fjr::wire {

const char* sample_defect(const EpisodeSpec& s);
const char* sample_defect(const Control& s);
const char* sample_defect(const Ack& s);
const char* sample_defect(const PlantState& s);
const char* sample_defect(const ControlCommand& s);
const char* sample_defect(const ReferenceSample& s);
const char* sample_defect(const EpisodeResult& s);
const char* sample_defect(const TraceChunk& s);
const char* sample_defect(const LaneStatus& s);

}  // namespace fjr::wire
