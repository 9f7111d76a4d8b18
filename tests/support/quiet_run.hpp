#pragma once

// The run options of a test that runs a scenario in-process: no progress lines.

#include "scenarios/scenario_result.hpp"

namespace hfdem::test {

inline RunOptions quiet_run() {
    RunOptions options;
    options.quiet = true;
    return options;
}

} // namespace hfdem::test
