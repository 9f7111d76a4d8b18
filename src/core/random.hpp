#pragma once

#include <cstdint>

namespace hfdem {

// Seeded generator with a fully specified output (splitmix64 seeding, xoshiro256**),
// so a seed gives the same specimen on every platform and standard library.
class Random {
  public:
    explicit Random(std::uint64_t seed);
    std::uint64_t next_u64();
    // Uniform in [0, 1) with 53 random bits.
    double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

    struct State {
        std::uint64_t s[4];
    };
    State state() const { return {{s_[0], s_[1], s_[2], s_[3]}}; }
    void set_state(const State& st);

  private:
    std::uint64_t s_[4];
};

} // namespace hfdem
