#include "fjr/lane/trace_chunker.hpp"

#include <utility>

namespace fjr {

TraceChunker::TraceChunker(std::size_t rows_per_chunk, Emit emit)
    : rows_per_chunk_(rows_per_chunk > 0 ? rows_per_chunk : 1), emit_(std::move(emit)) {}

void TraceChunker::reset(const std::vector<std::uint32_t>& members) {
  buf_.clear();
  next_index_ = 0;
  for (auto m : members) buf_[m].reserve(rows_per_chunk_);
}

void TraceChunker::add(std::uint32_t m, const TraceRow& row) {
  auto it = buf_.find(m);
  if (it == buf_.end()) return;
  it->second.push_back(row);
  if (it->second.size() >= rows_per_chunk_) emit(m, it->second);
}

void TraceChunker::flush() {
  for (auto& [m, rows] : buf_) emit(m, rows);
}

void TraceChunker::emit(std::uint32_t m, std::vector<TraceRow>& rows) {
  if (rows.empty()) return;
  if (emit_) emit_(m, next_index_, rows);
  ++next_index_;
  rows.clear();
}

}  // namespace fjr
