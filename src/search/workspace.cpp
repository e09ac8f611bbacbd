#include "canopy/search/workspace.hpp"

#include <algorithm>

namespace canopy {

void KeyIndex::clear() {
  size_ = 0;
  if (++gen_ == 0) {  // wrapped: really wipe once every 2^32 queries
    for (auto& s : slots_) s.gen = 0;
    gen_ = 1;
  }
}

std::uint64_t KeyIndex::hash(const SearchKey& k) {
  auto mix = [](std::uint64_t x) {
    x ^= x >> 33;
    x *= 0xff51afd7ed558ccdULL;
    x ^= x >> 33;
    x *= 0xc4ceb9fe1a85ec53ULL;
    x ^= x >> 33;
    return x;
  };
  return mix(k.a ^ mix(k.b ^ mix(k.c + 0x9e3779b97f4a7c15ULL)));
}

std::uint32_t KeyIndex::find(const SearchKey& key) const {
  if (slots_.empty()) return kNone;
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t i = hash(key) & mask;; i = (i + 1) & mask) {
    const Slot& s = slots_[i];
    if (s.gen != gen_) return kNone;
    if (s.key == key) return s.value;
  }
}

void KeyIndex::grow() {
  std::vector<Slot> old;
  old.swap(slots_);
  const std::uint32_t old_gen = gen_;
  slots_.assign(std::max<std::size_t>(1024, old.size() * 2), Slot{});
  gen_ = 1;
  const std::size_t mask = slots_.size() - 1;
  for (const Slot& s : old) {
    if (s.gen != old_gen) continue;
    std::size_t i = hash(s.key) & mask;
    while (slots_[i].gen == gen_) i = (i + 1) & mask;
    slots_[i] = s;
    slots_[i].gen = gen_;
  }
}

std::uint32_t KeyIndex::insert(const SearchKey& key, std::uint32_t value, bool& inserted) {
  if ((size_ + 1) * 2 > slots_.size()) grow();  // load factor <= 1/2
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t i = hash(key) & mask;; i = (i + 1) & mask) {
    Slot& s = slots_[i];
    if (s.gen != gen_) {
      s.key = key;
      s.value = value;
      s.gen = gen_;
      ++size_;
      inserted = true;
      return value;
    }
    if (s.key == key) {
      inserted = false;
      return s.value;
    }
  }
}

void OpenList::push(const OpenEntry& e) {
  heap_.push_back(e);
  std::size_t i = heap_.size() - 1;
  while (i > 0) {
    const std::size_t p = (i - 1) / 2;
    if (!before(heap_[i], heap_[p])) break;
    std::swap(heap_[i], heap_[p]);
    i = p;
  }
}

OpenEntry OpenList::pop() {
  OpenEntry top = heap_.front();
  heap_.front() = heap_.back();
  heap_.pop_back();
  const std::size_t n = heap_.size();
  std::size_t i = 0;
  while (true) {
    const std::size_t l = 2 * i + 1, r = l + 1;
    std::size_t m = i;
    if (l < n && before(heap_[l], heap_[m])) m = l;
    if (r < n && before(heap_[r], heap_[m])) m = r;
    if (m == i) break;
    std::swap(heap_[i], heap_[m]);
    i = m;
  }
  return top;
}

}  // namespace canopy
