// Names to indices, for the model's name lookups (issue 13): an open-addressing table of
// (hash, index) pairs, the names themselves left where they are (name(i) gives entry i's). One
// probe a lookup where std::unordered_map<std::string, int> took a node, a string and a
// malloc per entry: at a million bodies the reader's lookups went from about a second to a tenth.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string_view>
#include <vector>

namespace skymbd {

class NameIndex {
 public:
  /// Room for n names without growing.
  void reserve(std::size_t n) {
    if (2 * n > slots_.size()) rehash(capacityFor(n));
  }
  /// The index stored under name, or -1. name(i) is the name of index i.
  template <class NameOf>
  int find(std::string_view name, const NameOf& nameOf) const {
    if (slots_.empty()) return -1;
    const std::uint32_t h = hashOf(name);
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t k = h & mask;; k = (k + 1) & mask) {
      const Slot& s = slots_[k];
      if (s.index < 0) return -1;
      if (s.hash == h && std::string_view(nameOf(s.index)) == name) return s.index;
    }
  }
  /// Stores index under name unless the name is there: then returns the index it has (and
  /// stores nothing), else -1.
  template <class NameOf>
  int insert(std::string_view name, int index, const NameOf& nameOf) {
    if (2 * (size_ + 1) > slots_.size()) rehash(capacityFor(size_ + 1));
    const std::uint32_t h = hashOf(name);
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t k = h & mask;; k = (k + 1) & mask) {
      Slot& s = slots_[k];
      if (s.index < 0) {
        s = {h, index};
        ++size_;
        return -1;
      }
      if (s.hash == h && std::string_view(nameOf(s.index)) == name) return s.index;
    }
  }
  std::size_t size() const { return size_; }
  /// Asks the cache for the slot where name's probe starts: a loop over many names that says
  /// this some names ahead of the one it inserts or finds waits for memory far less (the table
  /// of a million names is 16 MB, and every probe into it a miss: 80 % of Model::validate).
  void prefetch(std::string_view name) const {
    if (!slots_.empty()) __builtin_prefetch(&slots_[hashOf(name) & (slots_.size() - 1)]);
  }
  /// How far ahead a loop prefetches.
  static constexpr std::size_t kPrefetchAhead = 16;

 private:
  struct Slot {
    std::uint32_t hash = 0;
    int index = -1;
  };
  static std::uint32_t hashOf(std::string_view s) {
    const std::size_t h = std::hash<std::string_view>{}(s);
    return static_cast<std::uint32_t>(h ^ (h >> 32));
  }
  static std::size_t capacityFor(std::size_t n) {
    std::size_t c = 16;
    while (c < 2 * n) c *= 2;
    return c;
  }
  // (the stored hashes are enough to move the entries)
  void rehash(std::size_t capacity) {
    std::vector<Slot> old(capacity);
    old.swap(slots_);
    const std::size_t mask = capacity - 1;
    for (const Slot& s : old) {
      if (s.index < 0) continue;
      std::size_t k = s.hash & mask;
      while (slots_[k].index >= 0) k = (k + 1) & mask;
      slots_[k] = s;
    }
  }
  std::vector<Slot> slots_;
  std::size_t size_ = 0;
};

}  // namespace skymbd
