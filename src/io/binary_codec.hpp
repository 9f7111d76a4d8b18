#pragma once

// The little-endian binary writer and bounds-checked reader of checkpoints
// (docs/long-runs.md, "The format"). io/checkpoint owns the envelope; each owner of
// state writes its own section with these (io/state_codec for the engine's state, a
// scenario's recorder for its loop state), so that io knows no scenario type.

#include "core/vec2.hpp"

#include <bit>
#include <cstddef>
#include <cstdint>
#include <fmt/format.h>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace hfdem {

namespace codec_detail {
// The number of fields of an aggregate: the most initialisers T{...} accepts.
struct AnyField {
    template <class T> operator T() const; // never called: only for overload resolution
};
template <class T, std::size_t... I> constexpr bool brace_initialisable(std::index_sequence<I...>) {
    return requires {
        T{(void(I), AnyField{})...};
    };
}
template <class T, std::size_t N = 0> constexpr std::size_t field_count() {
    static_assert(std::is_aggregate_v<T>);
    if constexpr (brace_initialisable<T>(std::make_index_sequence<N + 1>{}))
        return field_count<T, N + 1>();
    else
        return N;
}

} // namespace codec_detail

// The number of fields of an aggregate: the most initialisers T{...} accepts. A codec
// that writes a record field by field asserts it, so that a record that grows (even by
// a bool that fits in padding, which sizeof misses) fails to compile until the codec
// and the format version follow.
template <class T> constexpr std::size_t aggregate_field_count() {
    return codec_detail::field_count<T>();
}

// A payload that cannot be decoded: what and where (the reader names the byte).
struct MalformedData {
    std::string what;
};

class BinaryWriter {
  public:
    explicit BinaryWriter(std::string& out) : out_(out) {}
    template <class T> void unsigned_le(T value) {
        static_assert(std::is_unsigned_v<T>);
        for (std::size_t b = 0; b < sizeof(T); ++b)
            out_.push_back(static_cast<char>((value >> (8 * b)) & 0xff));
    }
    void u8(std::uint8_t v) { unsigned_le(v); }
    void u32(std::uint32_t v) { unsigned_le(v); }
    void u64(std::uint64_t v) { unsigned_le(v); }
    void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
    void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
    void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
    void boolean(bool v) { u8(v ? 1 : 0); }
    void vec2(Vec2 v) {
        f64(v.x);
        f64(v.y);
    }
    void count(std::size_t n) { u64(static_cast<std::uint64_t>(n)); }
    void text(std::string_view s) {
        count(s.size());
        out_.append(s);
    }
    template <class T, class F> void list(const std::vector<T>& items, F write_one) {
        count(items.size());
        for (const T& item : items)
            write_one(item);
    }

  private:
    std::string& out_;
};

// Every read checks the bytes left and throws MalformedData, never reads past the end.
class BinaryReader {
  public:
    explicit BinaryReader(std::string_view bytes) : bytes_(bytes) {}
    std::size_t remaining() const { return bytes_.size() - at_; }
    template <class T> T unsigned_le() {
        need(sizeof(T), "a number");
        T value = 0;
        for (std::size_t b = 0; b < sizeof(T); ++b)
            value |= static_cast<T>(static_cast<unsigned char>(bytes_[at_ + b])) << (8 * b);
        at_ += sizeof(T);
        return value;
    }
    std::uint8_t u8() { return unsigned_le<std::uint8_t>(); }
    std::uint32_t u32() { return unsigned_le<std::uint32_t>(); }
    std::uint64_t u64() { return unsigned_le<std::uint64_t>(); }
    std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
    std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
    double f64() { return std::bit_cast<double>(u64()); }
    bool boolean() {
        const std::uint8_t v = u8();
        if (v > 1)
            throw MalformedData{fmt::format("a flag holds {} at byte {}", v, at_ - 1)};
        return v == 1;
    }
    template <class Enum> Enum enumeration(std::uint8_t count, const char* what) {
        const std::uint8_t v = u8();
        if (v >= count)
            throw MalformedData{fmt::format("{} {} is out of range at byte {}", what, v, at_ - 1)};
        return static_cast<Enum>(v);
    }
    Vec2 vec2() {
        const double x = f64();
        return {x, f64()};
    }
    // A count of items of at least `item_size` bytes each, checked against what is left
    // so that a bad count never allocates.
    std::size_t count(std::size_t item_size, const char* what) {
        const std::uint64_t n = u64();
        if (item_size > 0 && n > remaining() / item_size)
            throw MalformedData{
                fmt::format("{} {} cannot fit in the {} bytes left", what, n, remaining())};
        return static_cast<std::size_t>(n);
    }
    std::string text(const char* what) {
        const std::size_t n = count(1, what);
        std::string s(bytes_.substr(at_, n));
        at_ += n;
        return s;
    }
    template <class T, class F>
    void list(std::vector<T>& items, std::size_t item_size, const char* what, F read_one) {
        const std::size_t n = count(item_size, what);
        items.clear();
        items.reserve(n);
        for (std::size_t k = 0; k < n; ++k)
            items.push_back(read_one());
    }

  private:
    void need(std::size_t n, const char* what) {
        if (remaining() < n)
            throw MalformedData{fmt::format("the payload ends inside {} at byte {}", what, at_)};
    }
    std::string_view bytes_;
    std::size_t at_ = 0;
};

} // namespace hfdem
