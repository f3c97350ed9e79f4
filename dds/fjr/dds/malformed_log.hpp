#pragma once
// The record of samples that arrived but could not be used: bytes that do not decode as the
// topic's type (a bad encapsulation, a bool byte other than 0 or 1, a sequence or string
// longer than its IDL bound, a truncated payload) or a decoded sample that breaks the wire's
// rules (a string that is not UTF-8 or exceeds its bound). Every Reader of a Participant
// reports here (dds.hpp); the sample is dropped, the count grows, and the log names the writer
// at most once a second per writer, so a flood cannot flood the log. DDS-free: unit-tested
// with its own clock and sink (tests/dds/test_malformed_log.cpp).
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <unordered_map>

namespace fjr {

class MalformedLog {
 public:
  using Clock = std::function<std::int64_t()>;  // nanoseconds, monotonic
  using Sink = std::function<void(const std::string&)>;
  static constexpr std::int64_t kLogIntervalNs = 1'000'000'000;  // per writer
  static constexpr std::size_t kMaxWriters = 1024;               // remembered at once

  // who: the participant's name, first word of every line ("fjr-plant-lane0").
  // Defaults: CLOCK_MONOTONIC and standard error.
  explicit MalformedLog(std::string who, Clock clock = {}, Sink sink = {});

  // One sample (or `n`) on `topic` from `writer` (its GUID text) dropped for `reason`.
  void drop(const std::string& topic, const std::string& writer, const std::string& reason,
            std::uint64_t n = 1);
  std::uint64_t count() const;
  std::uint64_t lines_logged() const;

 private:
  struct PerWriter {
    std::int64_t last_log_ns = 0;
    std::uint64_t since_log = 0;  // drops not yet in a line
    bool logged = false;
  };
  std::string who_;
  Clock clock_;
  Sink sink_;
  mutable std::mutex mu_;
  std::uint64_t count_ = 0, lines_ = 0;
  std::unordered_map<std::string, PerWriter> writers_;
};

}  // namespace fjr
