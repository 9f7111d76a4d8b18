#pragma once

// A case as data: every key of the schema with the value it holds in a configuration,
// in the unit its name carries (docs/input-format.md). Used to write a run's resolved
// case (case.toml: every key, defaults included, so that the run can be repeated
// without the original file) and to record the inputs in summary.json.

#include "io/case_config.hpp"

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace hfdem {

// A key's value as a case file writes it: a number (in the key's unit), an integer, a
// string (text or choice), or a boolean (a choice between true and false).
using CaseValue = std::variant<double, std::int64_t, std::string, bool>;

struct CaseEntry {
    std::string path; // dotted: "rock.young_modulus_gpa"
    CaseValue value;
};

// Every key that applies to `config`, in schema order: keys whose presence condition
// does not hold (specimen.diameter_mm of a rectangle) and optional keys left unset are
// left out. A number is the one whose conversion to SI gives the configuration's value
// bit for bit, so that the entries load back to the same case (the same fingerprint).
std::vector<CaseEntry> case_entries(const CaseConfig& config);

// The entries as a TOML case file, one table per schema table, after `header` (comment
// lines, each starting with "# ").
std::string resolved_case_toml(const CaseConfig& config, std::string_view header);

// One table of the entries ("rock": "[rock]" and its keys, as in resolved_case_toml).
std::string case_table_toml(const CaseConfig& config, std::string_view table);

// The entries as a JSON object {"rock.young_modulus_gpa": 66.0, ...}.
nlohmann::ordered_json case_entries_json(const CaseConfig& config);

} // namespace hfdem
