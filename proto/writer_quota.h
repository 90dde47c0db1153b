#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <unordered_map>
#include <vector>

namespace ramone::wire {

// How many instances (keys: worker ids) each writer may create in one reader.
//
// A Cyclone DDS reader keeps an instance for every key a writer has written for as long as that
// writer lives (DDS has no reader-side call to drop an instance whose writer is still
// registered), so one writer that writes ever new worker ids makes the reader grow without
// bound. A worker's status and result writers write one id each; this quota lets every writer
// create at most `ids_per_writer` instances and refuses its samples under any further key before
// the reader stores them (EnvelopeReader installs it as the topic's content filter, which Cyclone
// applies before it creates an instance).
//
// Memory is bounded: at most `max_writers` writers are remembered, `ids_per_writer` instance
// handles each; a sample from a writer beyond that is refused until Retain() has dropped the
// writers that are gone. Admit() costs one hash lookup and no allocation once the writer is
// known, so an unknown id costs the same however many were seen. Thread-safe: Admit runs on
// DDS's receive thread, the rest on the reader's owner.
// Pure bookkeeping, no DDS calls.
class WriterQuota {
 public:
  static constexpr uint32_t kMaxIdsPerWriter = 8;

  // Throws std::invalid_argument unless 1 <= ids_per_writer <= kMaxIdsPerWriter and
  // max_writers >= 1.
  WriterQuota(uint32_t ids_per_writer, size_t max_writers);

  // Whether a sample of instance `instance` from writer `writer` (DDS instance handles) may be
  // stored: the writer already created that instance, or has created fewer than ids_per_writer.
  bool Admit(uint64_t writer, uint64_t instance);
  // Forgets every writer not in `live` (the reader's matched publications).
  void Retain(const std::vector<uint64_t>& live);

  size_t writers() const;
  uint32_t ids_per_writer() const { return ids_per_writer_; }
  size_t max_writers() const { return max_writers_; }
  // Samples refused so far (a new key past a writer's quota, or a writer past max_writers).
  uint64_t refused() const { return refused_.load(std::memory_order_relaxed); }

 private:
  struct Ids {
    std::array<uint64_t, kMaxIdsPerWriter> instance{};
    uint32_t n = 0;
  };
  const uint32_t ids_per_writer_;
  const size_t max_writers_;
  mutable std::mutex mutex_;
  std::unordered_map<uint64_t, Ids> by_writer_;  // at most max_writers_ entries
  std::atomic<uint64_t> refused_{0};
};

}  // namespace ramone::wire
