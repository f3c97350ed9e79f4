#pragma once
// The controller node's trace rows, cut into chunks (DDS-free). Rows of the traced members are
// kept per member; a member's buffer goes out as one chunk when it holds rows_per_chunk rows
// (TRACE_CHUNK_ROWS on the wire), and flush() sends every non-empty buffer at the end of the
// episode, members in increasing order. Chunks are numbered 0, 1, ... over the episode and all
// members, so the client knows from EpisodeResult.trace_chunks how many to wait for.
#include <cstdint>
#include <functional>
#include <map>
#include <vector>

#include "fjr/core/trace_row.hpp"

namespace fjr {

class TraceChunker {
 public:
  using Emit = std::function<void(std::uint32_t member, std::uint32_t chunk_index,
                                  const std::vector<TraceRow>& rows)>;
  TraceChunker(std::size_t rows_per_chunk, Emit emit);

  // A new episode tracing `members` (empty: no trace); the chunk count starts at 0.
  void reset(const std::vector<std::uint32_t>& members);
  // A row of member m; rows of members not traced are dropped.
  void add(std::uint32_t m, const TraceRow& row);
  // Sends the partial chunks of every member.
  void flush();
  std::uint32_t chunks() const { return next_index_; }

 private:
  void emit(std::uint32_t m, std::vector<TraceRow>& rows);

  std::size_t rows_per_chunk_;
  Emit emit_;
  std::map<std::uint32_t, std::vector<TraceRow>> buf_;
  std::uint32_t next_index_ = 0;
};

}  // namespace fjr
