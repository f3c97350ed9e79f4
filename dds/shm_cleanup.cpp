#include "fjr/dds/shm_cleanup.hpp"

#include <dirent.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>

namespace fjr {

namespace {

using FileId = std::pair<dev_t, ino_t>;

bool starts_with(const std::string& s, const char* p) {
  return s.rfind(p, 0) == 0;
}

bool is_pid(const char* n) {
  if (!*n) return false;
  for (; *n; ++n)
    if (*n < '0' || *n > '9') return false;
  return true;
}

// Every (dev, inode) on device `shm_dev` that a live process has open or mapped. false when a
// process of our user could not be inspected (then nothing may be removed).
bool files_in_use(dev_t shm_dev, std::set<FileId>& out) {
  DIR* proc = opendir("/proc");
  if (!proc) return false;
  const uid_t me = geteuid();
  bool complete = true;
  while (dirent* e = readdir(proc)) {
    if (!is_pid(e->d_name)) continue;
    const std::string base = std::string("/proc/") + e->d_name;
    struct stat ps {};
    if (stat(base.c_str(), &ps) != 0) continue;  // gone
    bool fds_read = false, maps_read = false;
    // Open descriptors: stat() follows the magic link to the file itself (even if deleted).
    if (DIR* fds = opendir((base + "/fd").c_str())) {
      fds_read = true;
      while (dirent* f = readdir(fds)) {
        if (!is_pid(f->d_name)) continue;
        struct stat st {};
        if (stat((base + "/fd/" + f->d_name).c_str(), &st) == 0 && st.st_dev == shm_dev)
          out.emplace(st.st_dev, st.st_ino);
      }
      closedir(fds);
    }
    // Mappings: "addr perms offset maj:min inode path".
    std::ifstream maps(base + "/maps");
    if (maps) {
      maps_read = true;
      std::string line;
      while (std::getline(maps, line)) {
        std::istringstream ls(line);
        std::string addr, perms, off, dev;
        unsigned long long ino = 0;
        if (!(ls >> addr >> perms >> off >> dev >> ino) || ino == 0) continue;
        unsigned maj = 0, min = 0;
        if (std::sscanf(dev.c_str(), "%x:%x", &maj, &min) != 2) continue;
        const dev_t d = makedev(maj, min);
        if (d == shm_dev) out.emplace(d, static_cast<ino_t>(ino));
      }
    }
    // A process of our user that we cannot inspect at all may hold anything. (One whose maps
    // alone are hidden, like a container's init, is judged by its descriptors.)
    if (!fds_read && !maps_read && ps.st_uid == me && access(base.c_str(), F_OK) == 0)
      complete = false;
  }
  closedir(proc);
  return complete;
}

std::vector<std::string> scan(double min_age_s, const std::string& dir, bool remove) {
  std::vector<std::string> result;
  struct stat ds {};
  if (stat(dir.c_str(), &ds) != 0) return result;
  // Candidates first (cheap), then the /proc scan only if there are any.
  struct Cand {
    std::string name;
    FileId id;
  };
  std::vector<Cand> cands;
  const std::time_t now = std::time(nullptr);
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string n = e->d_name;
      if (!is_fastdds_shm_name(n)) continue;
      struct stat st {};
      if (lstat((dir + "/" + n).c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;
      const std::time_t last = std::max(st.st_mtime, st.st_ctime);
      if (static_cast<double>(now - last) < min_age_s) continue;
      cands.push_back({n, {st.st_dev, st.st_ino}});
    }
    closedir(d);
  }
  if (cands.empty()) return result;
  std::set<FileId> used;
  if (!files_in_use(ds.st_dev, used)) return result;
  for (const auto& c : cands) {
    if (used.count(c.id)) continue;
    if (remove) {
      // Only the file we examined: skip it if the name now points elsewhere.
      struct stat st {};
      const std::string p = dir + "/" + c.name;
      if (lstat(p.c_str(), &st) != 0 || st.st_ino != c.id.second) continue;
      if (unlink(p.c_str()) != 0) continue;
    }
    result.push_back(c.name);
  }
  return result;
}

}  // namespace

bool is_fastdds_shm_name(const std::string& n) {
  return starts_with(n, "fastrtps_") || starts_with(n, "fast_datasharing_") ||
         starts_with(n, "sem.fastrtps_") || starts_with(n, "sem.fast_datasharing_");
}

std::vector<std::string> stale_shm_files(double min_age_s, const std::string& dir) {
  return scan(min_age_s, dir, false);
}

std::vector<std::string> remove_stale_shm(double min_age_s, const std::string& dir) {
  return scan(min_age_s, dir, true);
}

void clean_stale_shm() {
  try {
    (void)remove_stale_shm();
  } catch (...) {
  }
}

}  // namespace fjr
