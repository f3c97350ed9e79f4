#include "fjr/lane/reference_window.hpp"

#include <iterator>

namespace fjr {

void ReferenceWindow::reset(std::int64_t last_step, std::int64_t now) {
  refs_.clear();
  last_step_ = last_step;
  wait_from_ns_ = now;
}

bool ReferenceWindow::wants(std::int64_t k, std::int64_t expect) const {
  return k >= expect && k <= last_step_ && refs_.count(k) == 0;
}

void ReferenceWindow::put(std::int64_t k, const ReferenceData& d) {
  refs_.emplace(k, d);
}

const ReferenceData* ReferenceWindow::find(std::int64_t k) const {
  auto it = refs_.find(k);
  return it == refs_.end() ? nullptr : &it->second;
}

void ReferenceWindow::consume_through(std::int64_t k) {
  refs_.erase(refs_.begin(), refs_.upper_bound(k));
}

bool ReferenceWindow::rerequest_due(std::int64_t now, std::int64_t expect, bool have_state) {
  if (!have_state || refs_.count(expect) != 0 || now - wait_from_ns_ <= kRerequestNs) return false;
  wait_from_ns_ = now;
  return true;
}

}  // namespace fjr
