#pragma once

#include <chrono>

namespace hfdem {

// Wall-clock seconds since `start` (steady clock): run times in reports and bursts.
inline double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

} // namespace hfdem
