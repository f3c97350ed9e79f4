#include "fjr/dds/malformed_log.hpp"

#include <time.h>

#include <iostream>
#include <utility>

namespace fjr {

namespace {
std::int64_t monotonic_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
// Printable ASCII only: a reason or writer text never carries a byte that could break a log.
std::string printable(const std::string& s) {
  std::string out = s.substr(0, 200);
  for (char& c : out)
    if (c < 0x20 || c > 0x7e) c = '?';
  return out;
}

}  // namespace

MalformedLog::MalformedLog(std::string who, Clock clock, Sink sink)
    : who_(std::move(who)), clock_(std::move(clock)), sink_(std::move(sink)) {
  if (!clock_) clock_ = monotonic_now_ns;
  if (!sink_) sink_ = [](const std::string& line) { std::cerr << line << std::endl; };
}

void MalformedLog::drop(const std::string& topic, const std::string& writer,
                        const std::string& reason, std::uint64_t n) {
  std::string line;
  {
    std::lock_guard<std::mutex> g(mu_);
    count_ += n;
    const std::int64_t now = clock_();
    if (writers_.size() >= kMaxWriters && writers_.find(writer) == writers_.end()) {
      // A stranger that makes writer after writer: forget the quiet ones, then everyone.
      for (auto it = writers_.begin(); it != writers_.end();)
        it = (now - it->second.last_log_ns >= kLogIntervalNs) ? writers_.erase(it) : std::next(it);
      if (writers_.size() >= kMaxWriters) writers_.clear();
    }
    PerWriter& w = writers_[writer];
    w.since_log += n;
    if (w.logged && now - w.last_log_ns < kLogIntervalNs) return;
    line = who_ + ": dropped " + std::to_string(w.since_log) + " malformed " + topic +
           " sample(s) from writer " + printable(writer) + " (" + printable(reason) + "); " +
           std::to_string(count_) + " malformed in all";
    w.logged = true;
    w.last_log_ns = now;
    w.since_log = 0;
    ++lines_;
  }
  sink_(line);
}

std::uint64_t MalformedLog::count() const {
  std::lock_guard<std::mutex> g(mu_);
  return count_;
}

std::uint64_t MalformedLog::lines_logged() const {
  std::lock_guard<std::mutex> g(mu_);
  return lines_;
}

}  // namespace fjr
