#pragma once

// A parameter study from one case (`hfdem sweep`, the Python API's hfdem.sweep): each
// combination of the varied keys' values becomes a resolved case file (the base case
// with those keys set, io/case_values.hpp), and the cases run as a batch (case_batch.hpp):
// resumable, finished ones skipped, and the comparison table's first columns are the
// varied keys.

#include "io/case_config.hpp"
#include "scenarios/case_batch.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace hfdem {

// One varied key and its values, each a TOML value as --set takes it.
struct SweepFactor {
    std::string key;
    std::vector<std::string> values;
};

enum class SweepDesign {
    factorial,     // every combination of the values
    one_at_a_time, // the base case, then each value of each factor with the others as based
};

// "key=v1,v2,v3" (values split at commas: a value holding a comma is not supported).
// InputError naming --vary when there is no '=', no key or no value.
SweepFactor parse_sweep_factor(const std::string& text);

struct SweepCase {
    std::string name; // "A1-low" + "-viscosity_pa_s=0.1" per set key, file-name safe
    std::vector<CaseOverride> overrides;
};

// One case of a study, named after the base and the values it sets.
SweepCase sweep_case(const std::string& base_name, std::vector<CaseOverride> overrides);

// The cases of the design, named after the base and the values they set.
std::vector<SweepCase> sweep_cases(const std::string& base_name,
                                   const std::vector<SweepFactor>& factors, SweepDesign design);

// Loads the base case with each case's overrides (InputError, naming the case, for a
// value the schema refuses: before anything runs) and writes its resolved case file
// into `cases_dir` as NAME.toml. Returns the batch's cases, in the design's order.
std::vector<BatchCase> write_sweep_cases(const std::filesystem::path& base_file,
                                         const std::vector<SweepCase>& cases,
                                         const std::filesystem::path& cases_dir);

} // namespace hfdem
