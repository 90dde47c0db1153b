#include "proto/writer_quota.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace ramone::wire {

WriterQuota::WriterQuota(uint32_t ids_per_writer, size_t max_writers)
    : ids_per_writer_(ids_per_writer), max_writers_(max_writers) {
  if (ids_per_writer < 1 || ids_per_writer > kMaxIdsPerWriter) {
    throw std::invalid_argument("WriterQuota: ids_per_writer must be in [1, " +
                                std::to_string(kMaxIdsPerWriter) + "], got " +
                                std::to_string(ids_per_writer));
  }
  if (max_writers < 1) throw std::invalid_argument("WriterQuota: max_writers must be >= 1");
  by_writer_.reserve(max_writers);  // no rehash (allocation) while the reader is flooded
}

bool WriterQuota::Admit(uint64_t writer, uint64_t instance) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = by_writer_.find(writer);
  if (it == by_writer_.end()) {
    if (by_writer_.size() >= max_writers_) {
      refused_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    it = by_writer_.emplace(writer, Ids{}).first;
  }
  Ids& ids = it->second;
  const auto end = ids.instance.begin() + ids.n;
  if (std::find(ids.instance.begin(), end, instance) != end) return true;
  if (ids.n >= ids_per_writer_) {
    refused_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  ids.instance[ids.n++] = instance;
  return true;
}

void WriterQuota::Retain(const std::vector<uint64_t>& live) {
  std::vector<uint64_t> sorted = live;
  std::sort(sorted.begin(), sorted.end());
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = by_writer_.begin(); it != by_writer_.end();) {
    if (!std::binary_search(sorted.begin(), sorted.end(), it->first)) {
      it = by_writer_.erase(it);
    } else {
      ++it;
    }
  }
}

size_t WriterQuota::writers() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return by_writer_.size();
}

}  // namespace ramone::wire
