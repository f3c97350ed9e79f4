#pragma once
// Leftovers of killed processes in /dev/shm (docs/fast_dds.md, "Faults"): a process killed by
// SIGKILL cannot delete its Fast DDS segments, port files, locks and semaphores
// (fastrtps_*, fast_datasharing_*, sem.fastrtps_*); `fastdds shm clean` removes only some.
//
// A file is stale when no live process has it open (/proc/*/fd) or mapped (/proc/*/maps),
// compared by device and inode, and it was last modified or changed more than min_age_s ago
// (a process that is just creating a segment has not mapped it yet). Stale files are removed.
// If a process of our own user cannot be inspected at all, nothing is removed (unknown is in
// use); one whose maps alone are unreadable (a container's init) is judged by its descriptors.
//
// Residual race: a participant that is opening an existing, stale port file at the moment of
// the scan may lose it; the launcher therefore cleans before it starts any node, and a node
// cleans before it creates its participant.
#include <string>
#include <vector>

namespace fjr {

inline constexpr double kShmStaleAgeS = 3.0;

// The names (not paths) of the stale Fast DDS files in dir.
std::vector<std::string> stale_shm_files(double min_age_s = kShmStaleAgeS,
                                         const std::string& dir = "/dev/shm");
// Removes them; returns the names removed.
std::vector<std::string> remove_stale_shm(double min_age_s = kShmStaleAgeS,
                                          const std::string& dir = "/dev/shm");
// remove_stale_shm() with the defaults, errors swallowed (never throws).
void clean_stale_shm();
// true for the names Fast DDS uses in /dev/shm.
bool is_fastdds_shm_name(const std::string& name);

}  // namespace fjr
