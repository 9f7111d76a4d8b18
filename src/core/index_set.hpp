#pragma once

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace hfdem {

// A set of indices in [0, size) as a bitset: insert and lookup in O(1), iteration in
// increasing order at a cost of size / 64 words plus the members, clear at the cost of
// the words in use. For the small, changing subsets of a large index range that a step
// visits in a fixed order (the wet region of the flow network). Allocation-free after
// resize().
class IndexSet {
  public:
    void resize(std::size_t size) {
        words_.assign((size + 63) / 64, 0);
        count_ = 0;
    }
    // True when k was not a member before.
    bool insert(std::size_t k) {
        std::uint64_t& word = words_[k >> 6];
        const std::uint64_t bit = std::uint64_t{1} << (k & 63);
        if ((word & bit) != 0)
            return false;
        word |= bit;
        ++count_;
        return true;
    }
    bool contains(std::size_t k) const { return (words_[k >> 6] >> (k & 63) & 1) != 0; }
    std::size_t count() const { return count_; }
    bool empty() const { return count_ == 0; }
    void clear() {
        for (std::uint64_t& word : words_)
            word = 0;
        count_ = 0;
    }
    // Every index of [0, size) a member (size as given to resize()).
    void insert_all(std::size_t size) {
        for (std::uint64_t& word : words_)
            word = ~std::uint64_t{0};
        if (size % 64 != 0 && !words_.empty())
            words_.back() = (std::uint64_t{1} << (size % 64)) - 1;
        count_ = size;
    }
    // Calls f(k) for every member k, in increasing order.
    template <class F> void for_each(F&& f) const { for_each_between(0, words_.size() * 64, f); }
    // The same for the members in [begin, end), begin a multiple of 64 (so that threads
    // can share the set out in blocks of whole words).
    template <class F> void for_each_between(std::size_t begin, std::size_t end, F&& f) const {
        const std::size_t last = std::min(words_.size(), (end + 63) / 64);
        for (std::size_t w = begin / 64; w < last; ++w) {
            std::uint64_t word = words_[w];
            while (word != 0) {
                const std::size_t k = w * 64 + static_cast<std::size_t>(std::countr_zero(word));
                if (k >= end)
                    return;
                f(k);
                word &= word - 1;
            }
        }
    }
    void swap(IndexSet& other) noexcept {
        words_.swap(other.words_);
        std::swap(count_, other.count_);
    }

  private:
    std::vector<std::uint64_t> words_;
    std::size_t count_ = 0;
};

} // namespace hfdem
