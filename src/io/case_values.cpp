#include "io/case_values.hpp"

#include "io/case_schema.hpp"

#include <cmath>
#include <fmt/format.h>
#include <iterator>
#include <map>
#include <toml++/toml.h>

namespace hfdem {

namespace {

// A double as a TOML float: the shortest decimal that reads back as it, with a point
// or an exponent ("1" would be an integer: valid for a real key, but read as a count).
std::string toml_number(double x) {
    std::string text = fmt::format("{}", x);
    if (text.find_first_of(".eEn") == std::string::npos)
        text += ".0";
    return text;
}

// The value in the key's unit whose conversion back (the loader's unit_to_si of the
// decimal written for it) is `si` exactly; the plain conversion when no
// double within a few ulps of it is (never seen for the schema's units).
double file_value(double si, const Unit& unit) {
    const double plain = unit_from_si(si, unit);
    // Read back as the loader reads it: by the TOML library, whose decimal conversion
    // may differ from the C library's in the last bit.
    const auto exact = [&](double candidate) {
        const toml::table t = toml::parse("v = " + toml_number(candidate));
        return unit_to_si(t["v"].value_or(0.0), unit) == si;
    };
    if (exact(plain))
        return plain;
    double up = plain, down = plain;
    for (int k = 0; k < 8; ++k) {
        up = std::nextafter(up, INFINITY);
        down = std::nextafter(down, -INFINITY);
        if (exact(up))
            return up;
        if (exact(down))
            return down;
    }
    return plain;
}

bool applies(const SchemaKey& key, const CaseConfig& config, const CaseSchema& schema) {
    if (key.presence.kind != Presence::Kind::when)
        return true;
    const SchemaKey* condition = schema.find_key(key.presence.key);
    if (!condition)
        return true;
    const auto value = condition->fetch(config);
    return value && std::holds_alternative<std::string>(*value) &&
           std::get<std::string>(*value) == key.presence.value;
}

bool is_boolean_choice(const SchemaKey& key) {
    return key.kind == ValueKind::choice && key.choices.size() == 2 &&
           ((key.choices[0] == "true" && key.choices[1] == "false") ||
            (key.choices[0] == "false" && key.choices[1] == "true"));
}

std::string toml_string(const std::string& text) {
    std::string out = "\"";
    for (char c : text) {
        const auto byte = static_cast<unsigned char>(c);
        if (c == '"' || c == '\\')
            (out += '\\') += c;
        else if (byte < 0x20 || byte == 0x7f)
            out += fmt::format("\\u{:04X}", byte); // a TOML basic string holds no control
        else
            out += c;
    }
    return out + "\"";
}

std::string toml_text(const CaseValue& value) {
    if (const auto* x = std::get_if<double>(&value))
        return toml_number(*x);
    if (const auto* i = std::get_if<std::int64_t>(&value))
        return std::to_string(*i);
    if (const auto* b = std::get_if<bool>(&value))
        return *b ? "true" : "false";
    return toml_string(std::get<std::string>(value));
}

} // namespace

std::vector<CaseEntry> case_entries(const CaseConfig& config) {
    const CaseSchema& schema = case_schema();
    std::vector<CaseEntry> entries;
    for (const SchemaKey& key : schema.keys) {
        if (!applies(key, config, schema))
            continue;
        const auto value = key.fetch(config);
        if (!value)
            continue;
        CaseEntry entry{key.path, {}};
        if (const auto* real = std::get_if<double>(&*value))
            entry.value = file_value(*real, key.unit);
        else if (const auto* integer = std::get_if<std::int64_t>(&*value))
            entry.value = *integer;
        else if (is_boolean_choice(key))
            entry.value = std::get<std::string>(*value) == "true";
        else
            entry.value = std::get<std::string>(*value);
        entries.push_back(std::move(entry));
    }
    return entries;
}

std::string resolved_case_toml(const CaseConfig& config, std::string_view header) {
    // Top-level keys first, then each table in the order of its first key.
    std::vector<std::string> tables;
    std::map<std::string, std::vector<const CaseEntry*>> by_table;
    const std::vector<CaseEntry> entries = case_entries(config);
    for (const CaseEntry& e : entries) {
        const auto dot = e.path.rfind('.');
        const std::string table = dot == std::string::npos ? "" : e.path.substr(0, dot);
        if (!by_table.count(table))
            tables.push_back(table);
        by_table[table].push_back(&e);
    }
    std::string out(header);
    auto it = std::back_inserter(out);
    const auto write_table = [&](const std::string& table) {
        if (!table.empty())
            fmt::format_to(it, "\n[{}]\n", table);
        for (const CaseEntry* e : by_table[table]) {
            const auto dot = e->path.rfind('.');
            const std::string name = dot == std::string::npos ? e->path : e->path.substr(dot + 1);
            fmt::format_to(it, "{} = {}\n", name, toml_text(e->value));
        }
    };
    if (by_table.count(""))
        write_table("");
    for (const std::string& table : tables)
        if (!table.empty())
            write_table(table);
    return out;
}

std::string case_table_toml(const CaseConfig& config, std::string_view table) {
    std::string out = fmt::format("[{}]\n", table);
    const std::string prefix = std::string(table) + ".";
    for (const CaseEntry& e : case_entries(config))
        if (e.path.starts_with(prefix) && e.path.find('.', prefix.size()) == std::string::npos)
            out += fmt::format("{} = {}\n", e.path.substr(prefix.size()), toml_text(e.value));
    return out;
}

nlohmann::ordered_json case_entries_json(const CaseConfig& config) {
    auto out = nlohmann::ordered_json::object();
    for (const CaseEntry& e : case_entries(config))
        std::visit([&](const auto& v) { out[e.path] = v; }, e.value);
    return out;
}

} // namespace hfdem
