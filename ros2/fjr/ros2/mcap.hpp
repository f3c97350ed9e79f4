#pragma once
// An MCAP file writer, written from the public MCAP format specification (major version 0),
// and the episode recording of `fjr run --record FILE.mcap` (docs/ros2.md, "MCAP recordings").
//
// The file is laid out as
//   magic, Header, Schema*, Channel*, Message*, Metadata*, Data End,
//   summary: Schema*, Channel*, Statistics, Metadata Index*,
//   summary offsets: one Summary Offset per group above, Footer, magic.
// Messages are written directly into the data section: no Chunk, hence no Message Index or
// Chunk Index records (chunks are optional; a reader then reads the file front to back).
// Both CRCs the format has outside chunks are computed: the Data End's data_section_crc (every
// byte from the file's start up to the Data End record) and the Footer's summary_crc (every
// byte from the summary's start through the Footer's summary_offset_start field). CRC-32 is
// the ISO-HDLC one (reflected polynomial 0xEDB88320, as zlib's crc32).
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "fjr/core/trace_row.hpp"

namespace fjr::ros2 {

std::uint32_t crc32(const std::uint8_t* data, std::size_t n, std::uint32_t crc = 0);

class McapWriter {
 public:
  // Writes the magic and the Header; throws std::runtime_error if the file cannot be created.
  McapWriter(const std::string& path, const std::string& profile, const std::string& library);
  ~McapWriter();  // closes the file without a summary if close() was not called
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  std::uint16_t add_schema(const std::string& name, const std::string& encoding,
                           const std::string& data);  // ids 1, 2, ...
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic,
                            const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata = {});  // 0, 1, ...
  void add_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                   std::uint64_t publish_time, const std::uint8_t* data, std::size_t size);
  void add_metadata(const std::string& name, const std::map<std::string, std::string>& entries);
  // Data End, the summary, the summary offsets, the Footer and the magic; throws
  // std::runtime_error if any write failed.
  void close();
  std::uint64_t bytes() const { return offset_; }
  std::uint64_t messages() const { return message_count_; }

 private:
  void record(std::uint8_t op, const std::vector<std::uint8_t>& content);
  void put(const std::vector<std::uint8_t>& bytes);

  std::string path_;
  std::FILE* f_ = nullptr;
  bool failed_ = false;
  std::uint64_t offset_ = 0;
  std::uint32_t crc_ = 0;                                      // of every byte written so far
  std::vector<std::vector<std::uint8_t>> schemas_, channels_;  // record contents, for the summary
  struct MetaIndex {
    std::uint64_t offset, length;
    std::string name;
  };
  std::vector<MetaIndex> metadata_;
  std::map<std::uint16_t, std::uint64_t> per_channel_;
  std::uint64_t message_count_ = 0, start_time_ = 0, end_time_ = 0;
};

// `fjr run --record FILE.mcap`: the episode of member 0 as a ROS 2 recording (profile "ros2",
// schemas "ros2msg", messages "cdr", the bytes the mirror puts on the wire), on the mirror's
// four topics (mirror.hpp) under the namespace ns; log and publish time of row k are both
// k h_ns (the simulated time). finish() adds the metadata record "fjr" (the summary and
// scenario name) and closes the file.
class McapEpisodeRecorder {
 public:
  McapEpisodeRecorder(const std::string& path, const std::string& ns, std::int64_t h_ns);
  ~McapEpisodeRecorder();
  void add(const TraceRow& r);
  void finish(const std::map<std::string, std::string>& metadata);
  std::uint64_t bytes() const;
  std::uint64_t messages() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The ros2msg schema text of a type fjr publishes (its .msg fields, then each dependency after
// a line of 80 '=' and "MSG: pkg/Type"), as rosbag2 stores it.
std::string ros2msg_schema(const std::string& ros_type);

}  // namespace fjr::ros2
