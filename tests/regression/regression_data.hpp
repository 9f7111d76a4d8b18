#pragma once

// The reference data of the regression tier (tests/regression/README.md): one JSON file
// per law or case in tests/regression/data/, holding what it is ("description"), its
// inputs, its reference outputs and the tolerance. A test builds the same document
// from the current code and either compares it with the file (the default) or, with
// HFDEM_REGENERATE_REGRESSION=1 in the environment, rewrites the file from it.
//
// Doubles are written in nlohmann-json's shortest round-trip form (the shortest
// decimal that reads back to the same double), so a file holds every value exactly and
// a diff of it shows which inputs and outputs changed.

#include "core/vec2.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace hfdem::regression {

using Json = nlohmann::ordered_json;
namespace fs = std::filesystem;

inline constexpr const char* regenerate_variable = "HFDEM_REGENERATE_REGRESSION";
inline constexpr const char* regenerate_command =
    "HFDEM_REGENERATE_REGRESSION=1 ctest --test-dir build -L regression";

// True when the tests are to rewrite their data files (HFDEM_REGENERATE_REGRESSION=1).
inline bool regenerating() {
    const char* value = std::getenv(regenerate_variable);
    return value != nullptr && std::string(value) == "1";
}

inline fs::path data_directory() {
    return fs::path(HFDEM_SOURCE_DIR) / "tests" / "regression" / "data";
}
inline fs::path data_file(const std::string& name) {
    return data_directory() / name;
}

// ---------------------------------------------------------------------------------
// Building a document

// A finite double as a JSON number (JSON has no NaN or infinity: a non-finite value in
// a reference would not read back, so it is an error here).
inline Json number(double x) {
    if (!std::isfinite(x))
        throw std::invalid_argument(fmt::format("regression data: non-finite value {}", x));
    return Json(x);
}
inline Json vec(Vec2 v) {
    return Json::array({number(v.x), number(v.y)});
}
inline Json numbers(const std::vector<double>& values) {
    Json out = Json::array();
    for (const double x : values)
        out.push_back(number(x));
    return out;
}

// The tolerance entry of a document: "exact", or a relative tolerance with its reason.
inline Json exact() {
    return "exact";
}
inline Json relative_tolerance(double relative, const std::string& reason) {
    return Json{{"relative", relative}, {"reason", reason}};
}

// ---------------------------------------------------------------------------------
// Writing: objects and arrays that fit on one line (within `width` columns) are
// written on one line, `{"a": 1, "b": [2, 3]}`; the others one member per line.

namespace detail {

inline std::string one_line(const Json& j) {
    if (j.is_array()) {
        std::string out = "[";
        for (std::size_t k = 0; k < j.size(); ++k) {
            out += k ? ", " : "";
            out += one_line(j[k]);
        }
        return out + "]";
    }
    if (j.is_object()) {
        std::string out = "{";
        bool first = true;
        for (const auto& [key, value] : j.items()) {
            // Appended piece by piece: `"" + string` chains draw a false
            // -Wstringop-overflow from GCC 12 under link-time optimisation.
            out += first ? "" : ", ";
            out += Json(key).dump();
            out += ": ";
            out += one_line(value);
            first = false;
        }
        return out + "}";
    }
    return j.dump();
}

inline void write_value(std::string& out, const Json& j, std::size_t indent, std::size_t used) {
    constexpr std::size_t width = 100;
    const std::string line = one_line(j);
    if ((!j.is_array() && !j.is_object()) || j.empty() || used + line.size() <= width) {
        out += line;
        return;
    }
    const std::string inner(indent + 2, ' ');
    out += j.is_array() ? "[\n" : "{\n";
    std::size_t k = 0;
    for (const auto& [key, value] : j.items()) {
        out += inner;
        std::size_t column = inner.size();
        if (j.is_object()) {
            const std::string name = Json(key).dump() + ": ";
            out += name;
            column += name.size();
        }
        write_value(out, value, indent + 2, column + 1);
        out += ++k < j.size() ? ",\n" : "\n";
    }
    out += std::string(indent, ' ') + (j.is_array() ? "]" : "}");
}

} // namespace detail

inline std::string format_document(const Json& document) {
    std::string out;
    detail::write_value(out, document, 0, 0);
    return out + "\n";
}

inline std::string read_text(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

inline void write_text(const fs::path& path, const std::string& text) {
    fs::create_directories(path.parent_path());
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out)
        throw std::runtime_error("cannot write " + path.string());
}

// Rewrites a data file (regeneration) and says so on stdout.
inline void rewrite_data_file(const fs::path& path, const std::string& text) {
    write_text(path, text);
    std::printf("[regression] rewrote %s\n", path.string().c_str());
    std::fflush(stdout);
}

// ---------------------------------------------------------------------------------
// Comparing

struct Tolerance {
    bool exact = true;
    double relative = 0.0;
    std::string text = "exact";
};

inline Tolerance tolerance_of(const Json& entry) {
    if (entry.is_string() && entry.get<std::string>() == "exact")
        return {};
    if (entry.is_object() && entry.contains("relative") && entry["relative"].is_number())
        return {false, entry["relative"].get<double>(),
                fmt::format("relative {:g}", entry["relative"].get<double>())};
    throw std::invalid_argument("regression data: a tolerance is \"exact\" or "
                                "{\"relative\": r, \"reason\": \"...\"}, not " +
                                entry.dump());
}

inline bool within(double reference, double value, const Tolerance& tol) {
    if (tol.exact)
        return reference == value;
    return std::abs(reference - value) <=
           tol.relative * std::max(std::abs(reference), std::abs(value));
}

inline std::string show(const Json& j) {
    if (j.is_number())
        return fmt::format("{:.17g}", j.get<double>());
    return detail::one_line(j);
}

// Every difference between `reference` and `value` below `path`, one line each
// ("path: reference R, value V"). Numbers are compared with `tol`, everything else
// exactly; "description" members (text for the reader) are not compared.
inline void collect_differences(const Json& reference, const Json& value, const std::string& path,
                                const Tolerance& tol, std::vector<std::string>& out) {
    const std::string where = path.empty() ? "(document)" : path;
    if (reference.is_number() && value.is_number()) {
        const double r = reference.get<double>(), v = value.get<double>();
        if (!within(r, v, tol))
            out.push_back(fmt::format("{}: reference {:.17g}, value {:.17g} (difference {:.3g}, "
                                      "relative {:.3g})",
                                      where, r, v, v - r,
                                      r != 0.0 ? (v - r) / std::abs(r) : INFINITY));
        return;
    }
    if (reference.type() != value.type()) {
        out.push_back(
            fmt::format("{}: reference {}, value {}", where, show(reference), show(value)));
        return;
    }
    if (reference.is_object()) {
        for (const auto& [key, ref] : reference.items()) {
            const std::string member = path.empty() ? key : path + "." + key;
            if (key == "description")
                continue;
            if (!value.contains(key))
                out.push_back(
                    fmt::format("{}: in the reference ({}), not produced", member, show(ref)));
            else
                collect_differences(ref, value[key], member, tol, out);
        }
        for (const auto& [key, val] : value.items())
            if (key != "description" && !reference.contains(key))
                out.push_back(fmt::format("{}: produced ({}), not in the reference",
                                          path.empty() ? key : path + "." + key, show(val)));
        return;
    }
    if (reference.is_array()) {
        if (reference.size() != value.size())
            out.push_back(fmt::format("{}: reference has {} entries, value {}", where,
                                      reference.size(), value.size()));
        for (std::size_t k = 0; k < std::min(reference.size(), value.size()); ++k)
            collect_differences(reference[k], value[k], fmt::format("{}[{}]", path, k), tol, out);
        return;
    }
    if (reference != value)
        out.push_back(
            fmt::format("{}: reference {}, value {}", where, show(reference), show(value)));
}

// The differences as one message, the first `limit` of them in full.
inline std::string list_differences(const std::vector<std::string>& differences,
                                    std::size_t limit = 40) {
    std::string out;
    for (std::size_t k = 0; k < std::min(limit, differences.size()); ++k)
        out += "  " + differences[k] + "\n";
    if (differences.size() > limit)
        out += fmt::format("  ... and {} more\n", differences.size() - limit);
    return out;
}

inline std::string regenerate_hint() {
    return fmt::format("If the change is intended (a physics change, never to silence a "
                       "refactor), regenerate with\n  {}\nand commit the data with the reason "
                       "in the commit message.",
                       regenerate_command);
}

inline std::string missing_file_message(const fs::path& path) {
    return fmt::format("reference file {} is missing: generate it with\n  {}\nand commit it "
                       "(tests/regression/README.md).",
                       path.string(), regenerate_command);
}

// The regression check of one document: `produced` (with its "tolerance" member) is
// compared with data/<name>, or written there when regenerating. A missing or
// unreadable file is a failure.
inline void check_against_reference(const std::string& name, const Json& produced) {
    const fs::path path = data_file(name);
#ifdef HFDEM_ARCH
    // The references are the portable build's bits (CMakeLists.txt, HFDEM_ARCH): a build
    // for one processor fuses multiply-adds and differs in the last bits.
    if (regenerating()) {
        ADD_FAILURE() << "not regenerating " << path.string()
                      << " from a build for -march=" << HFDEM_ARCH
                      << ": the references are the portable build's";
        return;
    }
    GTEST_SKIP() << "built for -march=" << HFDEM_ARCH
                 << ": the references hold for the portable build only";
#endif
    if (regenerating()) {
        rewrite_data_file(path, format_document(produced));
        return;
    }
    if (!fs::exists(path)) {
        ADD_FAILURE() << missing_file_message(path);
        return;
    }
    Json reference;
    try {
        reference = Json::parse(read_text(path));
    } catch (const std::exception& e) {
        ADD_FAILURE() << "reference file " << path.string() << " does not parse: " << e.what();
        return;
    }
    const Tolerance tol = tolerance_of(produced.at("tolerance"));
    std::vector<std::string> differences;
    collect_differences(reference, produced, "", tol, differences);
    if (!differences.empty())
        ADD_FAILURE() << path.string() << ": " << differences.size()
                      << " difference(s) from the reference (tolerance " << tol.text << "):\n"
                      << list_differences(differences) << regenerate_hint();
}

} // namespace hfdem::regression
