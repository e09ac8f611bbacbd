#pragma once
/// @file The reusable per-query workspace of the searches: an exact-key hash index (open
/// addressing, linear probing, generation-stamped so clearing is O(1)) and a binary-heap open
/// list. Both keep their storage across queries, so a replanning loop allocates only when a
/// query is larger than every earlier one.
#include <cstdint>
#include <vector>

namespace canopy {

/// An exact search-state key of up to 192 bits (e.g. vertex id and tile coordinates, or the
/// quantised state of the input-sampling baseline). Compared bit for bit, never by hash only.
struct SearchKey {
  std::uint64_t a = 0, b = 0, c = 0;
  bool operator==(const SearchKey& o) const { return a == o.a && b == o.b && c == o.c; }
};

/// Map from SearchKey to a node index (uint32).
class KeyIndex {
 public:
  static constexpr std::uint32_t kNone = 0xffffffffu;
  /// Forgets every key (O(1) except when the generation counter wraps).
  void clear();
  /// Index stored for `key`, or kNone.
  std::uint32_t find(const SearchKey& key) const;
  /// Returns the index stored for key; when absent stores `value` and sets inserted = true.
  std::uint32_t insert(const SearchKey& key, std::uint32_t value, bool& inserted);
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return slots_.size(); }

 private:
  struct Slot {
    SearchKey key;
    std::uint32_t value = kNone;
    std::uint32_t gen = 0;
  };
  static std::uint64_t hash(const SearchKey& k);
  void grow();
  std::vector<Slot> slots_;
  std::size_t size_ = 0;
  std::uint32_t gen_ = 1;
};

/// One open-list entry; `node` identifies the state, `parent` / `edge` the candidate edge
/// into it (used by lazy evaluation, where a state may be queued through several parents).
struct OpenEntry {
  double f = 0;
  double g = 0;
  std::uint32_t node = 0;
  std::uint32_t parent = 0;
  std::uint32_t edge = 0;
};

/// Binary min-heap on f (ties: larger g first, i.e. deeper states first).
class OpenList {
 public:
  void clear() { heap_.clear(); }
  bool empty() const { return heap_.empty(); }
  std::size_t size() const { return heap_.size(); }
  void push(const OpenEntry& e);
  OpenEntry pop();
  const OpenEntry& top() const { return heap_.front(); }

 private:
  static bool before(const OpenEntry& x, const OpenEntry& y) {
    return x.f < y.f || (x.f == y.f && x.g > y.g);
  }
  std::vector<OpenEntry> heap_;
};

}  // namespace canopy
