#pragma once
// The fjr topic names (docs/wire.md, "Topics, partitions and QoS"). A topic that several roles
// write is split per writer role (fjr/ack/plant, fjr/ack/reference, ...): a reader knows the
// writer's role from the topic, and under DDS-Security each role's permissions grant exactly
// the topics it writes, so a participant holding one role's certificate cannot write as another
// role (docs/wire.md, "Topics, partitions and QoS", its paragraph "Who writes what").
#include <cstdint>
#include <vector>

#include "fjr.h"

namespace fjr::topics {

inline constexpr const char* spec = "fjr/episode_spec";
inline constexpr const char* control = "fjr/control";
inline constexpr const char* state = "fjr/plant_state";
inline constexpr const char* command = "fjr/control_command";
inline constexpr const char* reference = "fjr/reference_sample";
inline constexpr const char* trace = "fjr/trace";

// Ack: every node of a lane; foreign recorders (dds.observers) answer the spec on their own.
inline constexpr const char* ack_plant = "fjr/ack/plant";
inline constexpr const char* ack_reference = "fjr/ack/reference";
inline constexpr const char* ack_controller = "fjr/ack/controller";
inline constexpr const char* ack_observer = "fjr/ack/observer";
// LaneStatus: every node of a lane.
inline constexpr const char* status_plant = "fjr/lane_status/plant";
inline constexpr const char* status_reference = "fjr/lane_status/reference";
inline constexpr const char* status_controller = "fjr/lane_status/controller";
// EpisodeResult: the controller; in real time also the plant (its timing or its failure).
inline constexpr const char* result_plant = "fjr/episode_result/plant";
inline constexpr const char* result_controller = "fjr/episode_result/controller";

// The topic a role (wire::ROLE_*) writes its acks, status or results on; nullptr when the role
// writes none there.
inline const char* ack_of(std::uint8_t role) {
  switch (role) {
    case wire::ROLE_PLANT:
      return ack_plant;
    case wire::ROLE_REFERENCE:
      return ack_reference;
    case wire::ROLE_CONTROLLER:
      return ack_controller;
    case wire::ROLE_OBSERVER:
      return ack_observer;
  }
  return nullptr;
}
inline const char* status_of(std::uint8_t role) {
  switch (role) {
    case wire::ROLE_PLANT:
      return status_plant;
    case wire::ROLE_REFERENCE:
      return status_reference;
    case wire::ROLE_CONTROLLER:
      return status_controller;
  }
  return nullptr;
}
inline const char* result_of(std::uint8_t role) {
  switch (role) {
    case wire::ROLE_PLANT:
      return result_plant;
    case wire::ROLE_CONTROLLER:
      return result_controller;
  }
  return nullptr;
}

// The three node roles, in the order lanes report them.
inline constexpr std::uint8_t kNodeRoles[] = {wire::ROLE_PLANT, wire::ROLE_REFERENCE,
                                              wire::ROLE_CONTROLLER};

// Every fjr topic (fjr-listen, the tests that cover every topic).
inline const std::vector<const char*>& all() {
  static const std::vector<const char*> v = {spec,          control,           ack_plant,
                                             ack_reference, ack_controller,    ack_observer,
                                             state,         command,           reference,
                                             result_plant,  result_controller, trace,
                                             status_plant,  status_reference,  status_controller};
  return v;
}

}  // namespace fjr::topics
