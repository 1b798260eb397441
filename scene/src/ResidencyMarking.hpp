// The marks of resident bricks while the residency is computed, shared by the
// rasterising threads: a dense bitset for grids that fit, else per thread a
// hash set. Private to Residency.cpp.
#pragma once

#include <atomic>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace thinvol::residency {

constexpr std::uint64_t kDenseLimit = std::uint64_t(1) << 28;  // bricks (32 MB of bits)

class DenseBits {
 public:
  explicit DenseBits(std::uint64_t n) : words_(std::size_t((n + 63) / 64)) {}
  bool has(std::uint64_t k) const {
    return (words_[std::size_t(k >> 6)].load(std::memory_order_relaxed) >> (k & 63)) & 1;
  }
  void mark(std::uint64_t k) {
    words_[std::size_t(k >> 6)].fetch_or(std::uint64_t(1) << (k & 63), std::memory_order_relaxed);
  }
  std::vector<std::uint64_t> keys() const {
    std::vector<std::uint64_t> out;
    for (std::size_t w = 0; w < words_.size(); ++w) {
      std::uint64_t bits = words_[w].load(std::memory_order_relaxed);
      while (bits) {
        out.push_back(std::uint64_t(w) * 64 + std::uint64_t(std::countr_zero(bits)));
        bits &= bits - 1;
      }
    }
    return out;
  }

 private:
  std::vector<std::atomic<std::uint64_t>> words_;
};

// Open addressing, linear probing; slots hold key + 1 (0 = empty).
class KeySet {
 public:
  KeySet() : slots_(1024, 0) {}
  bool has(std::uint64_t k) const {
    for (std::size_t i = slot(k);; i = (i + 1) & (slots_.size() - 1)) {
      if (slots_[i] == k + 1) return true;
      if (slots_[i] == 0) return false;
    }
  }
  void mark(std::uint64_t k) {
    if (2 * (count_ + 1) > slots_.size()) grow();
    insert(k);
  }
  void appendTo(std::vector<std::uint64_t>& out) const {
    for (std::uint64_t s : slots_)
      if (s) out.push_back(s - 1);
  }

 private:
  std::vector<std::uint64_t> slots_;
  std::size_t count_ = 0;

  std::size_t slot(std::uint64_t k) const {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdULL;
    k ^= k >> 33;
    return std::size_t(k) & (slots_.size() - 1);
  }
  void insert(std::uint64_t k) {
    for (std::size_t i = slot(k);; i = (i + 1) & (slots_.size() - 1)) {
      if (slots_[i] == k + 1) return;
      if (slots_[i] == 0) {
        slots_[i] = k + 1;
        ++count_;
        return;
      }
    }
  }
  void grow() {
    std::vector<std::uint64_t> old(slots_.size() * 2, 0);
    old.swap(slots_);
    count_ = 0;
    for (std::uint64_t s : old)
      if (s) insert(s - 1);
  }
};

struct DenseRef {
  DenseBits* bits;
  bool has(std::uint64_t k) const { return bits->has(k); }
  void mark(std::uint64_t k) { bits->mark(k); }
};

}  // namespace thinvol::residency
