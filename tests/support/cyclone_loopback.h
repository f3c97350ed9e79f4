/* The Cyclone DDS side of the interop tests (tests/interop/cyclone_observer.c,
 * tests/ros2/ros2_style_reader.c): the one domain configuration they run with, loopback only
 * (127.0.0.1, multicast on that interface alone, as fjr's own participants), and the
 * monotonic clock their bounded loops count against. */
#ifndef FJR_TESTS_CYCLONE_LOOPBACK_H
#define FJR_TESTS_CYCLONE_LOOPBACK_H

#include <stdint.h>
#include <time.h>

static const char* const kLoopbackConfig =
    "<CycloneDDS><Domain id=\"any\"><General><Interfaces>"
    "<NetworkInterface address=\"127.0.0.1\" multicast=\"true\"/></Interfaces>"
    "<AllowMulticast>true</AllowMulticast></General>"
    "<Internal><SocketReceiveBufferSize min=\"4MB\"/></Internal></Domain></CycloneDDS>";

static inline int64_t now_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (int64_t)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

#endif
