#pragma once

// The schema of a case file: one row per key (dotted path, type, unit and its factor
// to SI, range, default or requirement, doc string, and where the value lands in
// CaseConfig), the tables that hold them, and the rules that tie keys together.
//
// The loader (case_config.cpp) is driven entirely by this table, and the key
// reference of docs/input-format.md is generated from it (case_schema_markdown).
// To add a key: add a row in case_schema.cpp, then regenerate the doc page with
//   HFDEM_REGENERATE_DOCS=1 ./build/hfdem_unit_tests --gtest_filter='CaseConfigDocs*'

#include "io/case_config.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace hfdem {

enum class ValueKind {
    real,    // a TOML float or integer (integers are accepted), stored as double
    integer, // a TOML integer only (a float such as 1.0 is an error)
    text,    // a TOML string
    choice,  // a TOML string, one of SchemaKey::choices
};

// The unit a key is written in. Key names carry it (young_modulus_gpa); the loader
// converts once: value_si = value_in_file * to_si.
struct Unit {
    std::string_view symbol; // "" for dimensionless quantities
    double to_si = 1.0;
};

struct Bound {
    double value = 0.0; // in the unit of the file
    bool inclusive = true;
};

// The value of one key: double (real, in SI), int64 (integer), string (text, choice).
using SchemaValue = std::variant<double, std::int64_t, std::string>;

struct Presence {
    enum class Kind {
        optional, // may be left out; the default is CaseConfig's
        required, // must be given
        when,     // required when `key` has the string value `value`, not allowed otherwise
    };
    Kind kind = Kind::optional;
    std::string key;
    std::string value;
    std::string default_note; // shown as the default in the docs when there is no value
};

struct SchemaKey {
    std::string path; // dotted: "rock.young_modulus_gpa"; top-level keys have no dot
    ValueKind kind = ValueKind::real;
    Unit unit;
    std::optional<Bound> lower; // in the unit of the file
    std::optional<Bound> upper;
    Presence presence;
    std::vector<std::string> choices; // ValueKind::choice only
    std::string doc;
    // False for the keys that end a run or shape its report but never change a step (the
    // hydrofrac's stop criteria): they stay out of the checkpoint's case fingerprint, so
    // that a run resumed with another value continues (docs/long-runs.md).
    bool fingerprinted = true;
    // Writes a valid value (SI) into the configuration.
    std::function<void(CaseConfig&, const SchemaValue&)> store;
    // Reads the value back (SI); nullopt when the field is unset (an optional field).
    std::function<std::optional<SchemaValue>(const CaseConfig&)> fetch;

    std::string table() const; // "rock"; "" for a top-level key
    std::string name() const;  // "young_modulus_gpa"
};

struct SchemaTable {
    std::string name; // "" for the top level; dotted for nested tables
    std::string title;
    std::string doc;
};

// What a consistency rule sees: the configuration after every valid key was stored,
// and which keys hold a usable value (given and valid, or left out with a default).
struct RuleInput {
    const CaseConfig& config;
    std::function<bool(std::string_view path)> usable;
};

struct RuleViolation {
    std::string key; // where the issue is reported (its line, if given)
    std::string message;
};

// A constraint between keys. It is checked only once every key it reads is usable,
// so a bad value is reported once, by its own row, and not again by a rule.
struct ConsistencyRule {
    std::vector<std::string> keys; // the keys it reads
    std::string doc;               // one line, for the docs
    std::function<std::vector<RuleViolation>(const RuleInput&)> check;
};

struct CaseSchema {
    std::vector<SchemaTable> tables; // in the order of the docs
    std::vector<SchemaKey> keys;     // grouped by table, in the order of the docs
    std::vector<ConsistencyRule> rules;

    const SchemaKey* find_key(std::string_view path) const;
    const SchemaTable* find_table(std::string_view name) const;
};

const CaseSchema& case_schema();

// The key reference of docs/input-format.md (one section per table, then the rules),
// generated from the schema; the doc page holds it between these two markers.
std::string case_schema_markdown();
inline constexpr std::string_view schema_doc_begin_marker =
    "<!-- BEGIN KEY REFERENCE (generated from src/io/case_schema.cpp; do not edit) -->";
inline constexpr std::string_view schema_doc_end_marker = "<!-- END KEY REFERENCE -->";

// Helpers shared by the loader and the doc generator.
double unit_to_si(double value_in_file, const Unit& unit); // 0.5 mm -> 5e-4 (exactly the literal)
double unit_from_si(double value_si, const Unit& unit);
// Shortest round-trip form (1e-6, 0.55), or rounded to `significant` digits when > 0.
std::string format_number(double value, int significant = 0);
std::string describe_range(const SchemaKey& key);    // "0 <= value < 0.5", "" when unbounded
std::string describe_expected(const SchemaKey& key); // "a number (GPa)", "one of ..."
std::string describe_default(const SchemaKey& key);  // in the unit of the file
std::size_t edit_distance(std::string_view a, std::string_view b); // optimal string alignment

} // namespace hfdem
