// The case-file loader: parses TOML with toml++, then walks the schema of
// case_schema.cpp. Every problem of the file is collected (syntax, unknown keys,
// types, ranges, missing keys, consistency) and thrown at once as an InputError.

#include "io/case_config.hpp"

#include "core/error.hpp"
#include "io/case_schema.hpp"
#include "io/case_text_screen.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <toml++/toml.h>

namespace hfdem {

const char* scenario_name(ScenarioKind kind) {
    switch (kind) {
    case ScenarioKind::ucs:
        return "ucs";
    case ScenarioKind::brazilian:
        return "brazilian";
    case ScenarioKind::permeability:
        return "permeability";
    case ScenarioKind::hydrofrac:
        return "hydrofrac";
    }
    return "unknown";
}

namespace {

std::string lower(std::string_view text) {
    std::string out(text);
    for (char& c : out)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

// How far `typed` is from `candidate`, or nullopt when they are too far apart to
// suggest. A candidate that only adds a unit suffix (density -> density_kg_m3) is close.
std::optional<std::size_t> closeness(std::string_view typed, std::string_view candidate) {
    if (candidate.size() > typed.size() && candidate[typed.size()] == '_' &&
        lower(candidate.substr(0, typed.size())) == lower(typed))
        return 1;
    const std::size_t limit =
        std::max<std::size_t>(2, std::max(typed.size(), candidate.size()) / 3);
    // The distance is at least the difference in length: skip the O(|a| |b|) table
    // when that alone is too far (a megabyte-long key must not cost a gigabyte).
    const std::size_t longer = std::max(typed.size(), candidate.size());
    if (longer - std::min(typed.size(), candidate.size()) > limit)
        return std::nullopt;
    const std::string a = lower(typed), b = lower(candidate);
    const std::size_t d = edit_distance(a, b);
    if (d <= limit)
        return d;
    return std::nullopt;
}

std::string join_quoted(const std::vector<std::string>& items, const char* open,
                        const char* close) {
    std::string out;
    for (std::size_t i = 0; i < items.size(); ++i)
        out += (i == 0 ? "" : i + 1 == items.size() ? " or " : ", ") + (open + items[i] + close);
    return out;
}

// Keys longer than this are cut in the messages (the longest valid path has 32 characters).
constexpr std::size_t longest_key_shown = 100;

std::string truncate(std::string text, std::size_t limit = 60) {
    if (text.size() > limit) {
        text.resize(limit);
        text.append("...");
    }
    return text;
}

// A string as a TOML basic string: "a \"b\"\n".
std::string toml_quoted(std::string_view text) {
    std::string out = "\"";
    for (const char c : text) {
        const auto u = static_cast<unsigned char>(c);
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (u < 0x20 || u == 0x7f) {
            static const char* hex = "0123456789ABCDEF";
            out += "\\u00";
            out += hex[u >> 4];
            out += hex[u & 0xf];
        } else {
            out += c;
        }
    }
    return out + "\"";
}

// A value as written, for messages, cut off past `limit` characters. Written here,
// not with toml++'s formatter: toml++ 3.3's is undefined for inf, nan and the most
// negative integer inside arrays (its column count casts log10(inf) to size_t).
// The early return bounds the recursion by `limit` whatever the nesting.
void render_value(const toml::node& node, std::string& out, std::size_t limit) {
    if (out.size() > limit)
        return;
    switch (node.type()) {
    case toml::node_type::string:
        out += toml_quoted(node.as_string()->get());
        return;
    case toml::node_type::integer:
        out += std::to_string(node.as_integer()->get());
        return;
    case toml::node_type::floating_point:
        out += format_number(node.as_floating_point()->get());
        return;
    case toml::node_type::boolean:
        out += node.as_boolean()->get() ? "true" : "false";
        return;
    case toml::node_type::array: {
        out += '[';
        bool first = true;
        for (const auto& element : *node.as_array()) {
            if (!first)
                out += ", ";
            first = false;
            render_value(element, out, limit);
            if (out.size() > limit)
                return;
        }
        out += ']';
        return;
    }
    case toml::node_type::table: {
        out += '{';
        bool first = true;
        for (auto&& [key, value] : *node.as_table()) {
            out += first ? " " : ", ";
            first = false;
            out += toml_quoted(key.str());
            out += " = ";
            render_value(value, out, limit);
            if (out.size() > limit)
                return;
        }
        out += first ? "}" : " }";
        return;
    }
    case toml::node_type::date:
    case toml::node_type::time:
    case toml::node_type::date_time: {
        std::ostringstream text; // toml++ prints these field by field: no formatter
        if (const auto* d = node.as_date())
            text << *d;
        else if (const auto* t = node.as_time())
            text << *t;
        else
            text << *node.as_date_time();
        out += text.str();
        return;
    }
    case toml::node_type::none:
        return;
    }
}

// "the string \"66\"", "the integer 5", "a table"...
std::string describe_node(const toml::node& node) {
    constexpr std::size_t limit = 60;
    std::string value;
    render_value(node, value, limit);
    const auto labelled = [&](const char* label) {
        std::string out = label; // appended: GCC 12 -O3 misfires -Wrestrict on "a" + b
        out += value;
        return truncate(std::move(out), limit);
    };
    switch (node.type()) {
    case toml::node_type::string:
        return labelled("the string ");
    case toml::node_type::integer:
        return labelled("the integer ");
    case toml::node_type::floating_point:
        return labelled("the float ");
    case toml::node_type::boolean:
        return labelled("the boolean ");
    case toml::node_type::table:
        return "a table";
    case toml::node_type::array:
        return labelled("an array ");
    case toml::node_type::date:
        return labelled("the date ");
    case toml::node_type::time:
        return labelled("the time ");
    case toml::node_type::date_time:
        return labelled("the date-time ");
    case toml::node_type::none:
        break;
    }
    return "nothing";
}

std::string table_label(const std::string& table) {
    return table.empty() ? "at the top level" : "in table [" + table + "]";
}

// "[rock.extra]" for the table `name` inside `prefix`. (Built by appending: GCC 12's
// -Wrestrict misfires on "[" + std::string&& at -O3.)
std::string table_ref(const std::string& prefix, const std::string& name) {
    std::string out = "[";
    if (!prefix.empty()) {
        out += prefix;
        out += '.';
    }
    out += name;
    out += ']';
    return out;
}

std::string parent_of(const std::string& path) {
    const auto dot = path.rfind('.');
    return dot == std::string::npos ? std::string{} : path.substr(0, dot);
}

class Loader {
  public:
    explicit Loader(const std::string& file_name) : schema_(case_schema()), file_(file_name) {
        config_.source_file = file_name;
    }

    CaseConfig run(const std::string& text, const std::vector<CaseOverride>& overrides) {
        toml::table root;
        try {
            root = toml::parse(text, file_);
        } catch (const toml::parse_error& error) {
            const auto& where = error.source().begin;
            std::ostringstream message;
            message << "TOML syntax error";
            if (where.line > 0)
                message << " at line " << where.line << ", column " << where.column;
            message << ": " << error.description();
            report(static_cast<int>(where.line), "", message.str());
            throw InputError(issues_);
        }
        for (const CaseOverride& o : overrides)
            apply_override(root, o);

        walk(root, "");
        check_values(/*conditional=*/false);
        check_values(/*conditional=*/true);
        check_missing();
        check_rules();

        if (!issues_.empty()) {
            // File order; missing keys (line 0) last.
            std::stable_sort(issues_.begin(), issues_.end(), [](const auto& a, const auto& b) {
                const auto rank = [](int line) {
                    return line == 0 ? std::numeric_limits<int>::max() : line;
                };
                return rank(a.line) < rank(b.line);
            });
            throw InputError(issues_);
        }
        return config_;
    }

  private:
    const CaseSchema& schema_;
    std::string file_;
    CaseConfig config_;
    std::vector<InputIssue> issues_;
    std::map<std::string, const toml::node*> given_; // schema keys present in the file
    std::map<std::string, int> lines_;
    std::set<std::string> valid_;          // given, applicable and valid
    std::set<std::string> not_applicable_; // conditional keys whose condition is false

    std::set<std::string> overridden_; // keys set by --set

    // `o.value` at `o.key` of `root`, the tables on its way made where missing.
    void apply_override(toml::table& root, const CaseOverride& o) {
        overridden_.insert(o.key);
        toml::table parsed;
        try {
            parsed = toml::parse("value = " + o.value);
        } catch (const toml::parse_error&) {
            parsed.insert_or_assign("value", o.value); // not TOML: the text itself
        }
        toml::table* table = &root;
        std::string_view rest = o.key;
        for (auto dot = rest.find('.'); dot != std::string_view::npos; dot = rest.find('.')) {
            const std::string part(rest.substr(0, dot));
            rest.remove_prefix(dot + 1);
            auto* node = table->get(part);
            if (!node) {
                table = table->insert_or_assign(part, toml::table{}).first->second.as_table();
            } else if (auto* inner = node->as_table()) {
                table = inner;
            } else {
                report(0, o.key, "cannot be set: " + part + " is a value, not a table");
                return;
            }
        }
        if (rest.empty()) {
            report(0, o.key, "cannot be set: the key ends with a dot");
            return;
        }
        table->insert_or_assign(std::string(rest), *parsed.get("value"));
    }

    void report(int line, std::string key, std::string message) {
        if (!overridden_.empty() && overridden_.count(key))
            message += " (set by --set)";
        // No real key is that long; a garbage file's must not fill the terminal.
        if (key.size() > longest_key_shown) { // in place: GCC 12's LTO misfires
            key.resize(longest_key_shown);    // -Wstringop-overflow on a moved string
            key.append("...");
        }
        issues_.push_back({file_, line, std::move(key), std::move(message)});
    }

    int line_of(const std::string& path) const {
        const auto it = lines_.find(path);
        return it == lines_.end() ? 0 : it->second;
    }

    // Pass 1: every entry of the file is a schema key, a schema table, or an error.
    void walk(const toml::table& table, const std::string& prefix) {
        for (auto&& [k, node] : table) {
            const std::string name(k.str());
            const std::string path = prefix.empty() ? name : prefix + "." + name;
            int line = static_cast<int>(k.source().begin.line);
            if (line <= 0)
                line = static_cast<int>(node.source().begin.line);
            if (overridden_.count(path))
                line = 0; // not in the file: its source is the override's own text
            const bool plain = !name.empty() && name.find('.') == std::string::npos; // "a.b" = 1
            if (plain && schema_.find_key(path)) {
                given_[path] = &node;
                lines_[path] = line;
            } else if (plain && schema_.find_table(path)) {
                if (const auto* sub = node.as_table())
                    walk(*sub, path);
                else
                    report(line, path,
                           "expected a table [" + path + "], got " + describe_node(node));
            } else {
                report(line, path, unknown_message(name, prefix, node.is_table()));
            }
        }
    }

    std::string unknown_message(const std::string& name, const std::string& prefix,
                                bool is_table) const {
        // Candidates in the same table: its keys and its sub-tables.
        std::vector<std::string> local;
        for (const auto& key : schema_.keys)
            if (key.table() == prefix)
                local.push_back(key.name());
        std::vector<std::string> local_tables;
        for (const auto& table : schema_.tables)
            if (!table.name.empty() && parent_of(table.name) == prefix) {
                const auto dot = table.name.rfind('.');
                local_tables.push_back(dot == std::string::npos ? table.name
                                                                : table.name.substr(dot + 1));
            }

        std::string message = "unknown " + std::string(is_table ? "table" : "key") + " '" +
                              truncate(name, longest_key_shown) + "' " + table_label(prefix);
        std::size_t best_local = SIZE_MAX;
        std::vector<std::string> local_hits;
        const auto consider = [&](const std::string& candidate, const std::string& shown) {
            if (const auto d = closeness(name, candidate)) {
                if (*d < best_local) {
                    best_local = *d;
                    local_hits.clear();
                }
                if (*d == best_local)
                    local_hits.push_back(shown);
            }
        };
        for (const auto& candidate : local)
            consider(candidate, "'" + candidate + "'");
        for (const auto& candidate : local_tables)
            consider(candidate, table_ref(prefix, candidate));

        // A key of another table (the right name in the wrong place).
        std::size_t best_other = SIZE_MAX;
        std::vector<std::string> other_hits;
        if (!is_table) {
            for (const auto& key : schema_.keys) {
                if (key.table() == prefix)
                    continue;
                if (const auto d = closeness(name, key.name())) {
                    if (*d < best_other) {
                        best_other = *d;
                        other_hits.clear();
                    }
                    if (*d == best_other)
                        other_hits.push_back(key.path);
                }
            }
        }

        if (!other_hits.empty() && best_other < best_local) {
            const std::string leaf = schema_.find_key(other_hits.front())->name();
            const std::string where = other_hits.size() == 1
                                          ? "in table [" + parent_of(other_hits.front()) + "]"
                                          : "in another table";
            return message + "; did you mean " + join_quoted(other_hits, "'", "'") + "? ('" + leaf +
                   "' belongs " + where + ")";
        }
        if (!local_hits.empty())
            return message + "; did you mean " + join_quoted(local_hits, "", "") + "?";

        std::vector<std::string> all;
        for (const auto& candidate : local)
            all.push_back(candidate);
        for (const auto& candidate : local_tables)
            all.push_back(table_ref(prefix, candidate));
        std::string list;
        for (std::size_t i = 0; i < all.size(); ++i)
            list += (i == 0 ? "" : ", ") + all[i];
        return message + (all.empty() ? "" : "; valid here: " + list);
    }

    // Pass 2: types and ranges; conditional keys after the keys their condition reads.
    void check_values(bool conditional) {
        for (const auto& key : schema_.keys) {
            if ((key.presence.kind == Presence::Kind::when) != conditional)
                continue;
            const auto it = given_.find(key.path);
            if (conditional && !condition_holds(key)) {
                if (it != given_.end()) {
                    report(line_of(key.path), key.path,
                           "not allowed when " + key.presence.key + " = " +
                               condition_value_text(key) + " (it applies only when " +
                               key.presence.key + " = \"" + key.presence.value + "\")");
                }
                not_applicable_.insert(key.path);
                continue;
            }
            if (it == given_.end())
                continue;
            if (auto value = read_value(key, *it->second)) {
                key.store(config_, *value);
                valid_.insert(key.path);
            }
        }
    }

    // True when the condition key is usable and holds the value; a condition that
    // cannot be evaluated (its key missing or invalid) counts as "holds" so that the
    // key is still type-checked, and its absence is not reported.
    bool condition_holds(const SchemaKey& key) const {
        const auto value = condition_value(key);
        return !value || *value == key.presence.value;
    }

    std::optional<std::string> condition_value(const SchemaKey& key) const {
        const auto* condition = schema_.find_key(key.presence.key);
        if (!condition || !usable(condition->path))
            return std::nullopt;
        const auto value = condition->fetch(config_);
        if (!value || !std::holds_alternative<std::string>(*value))
            return std::nullopt;
        return std::get<std::string>(*value);
    }

    std::string condition_value_text(const SchemaKey& key) const {
        const auto value = condition_value(key);
        return value ? "\"" + *value + "\"" : "?";
    }

    bool usable(std::string_view path) const {
        const std::string p(path);
        if (valid_.count(p))
            return true;
        if (given_.count(p) || not_applicable_.count(p))
            return false;
        const auto* key = schema_.find_key(path);
        return key && key->presence.kind == Presence::Kind::optional;
    }

    std::optional<SchemaValue> read_value(const SchemaKey& key, const toml::node& node) {
        const int line = line_of(key.path);
        const auto fail = [&](const std::string& message) {
            report(line, key.path, message);
            return std::nullopt;
        };
        const auto wrong_type = [&]() {
            return fail("expected " + describe_expected(key) + ", got " + describe_node(node));
        };
        switch (key.kind) {
        case ValueKind::real: {
            double x = 0.0;
            if (const auto* f = node.as_floating_point())
                x = f->get();
            else if (const auto* i = node.as_integer())
                x = static_cast<double>(i->get());
            else
                return wrong_type();
            if (!std::isfinite(x))
                return fail("got " + format_number(x) + ", expected a finite number" +
                            unit_suffix(key));
            if (!in_range(key, x))
                return fail("got " + format_number(x) + ", expected " + describe_range(key) +
                            unit_suffix(key) + unit_slip_hint(key, x));
            return unit_to_si(x, key.unit);
        }
        case ValueKind::integer: {
            const auto* i = node.as_integer();
            if (!i)
                return wrong_type();
            if (!in_range(key, static_cast<double>(i->get())))
                return fail("got " + std::to_string(i->get()) + ", expected " +
                            describe_range(key) + unit_suffix(key));
            return i->get();
        }
        case ValueKind::text: {
            const auto* s = node.as_string();
            if (!s)
                return wrong_type();
            return s->get();
        }
        case ValueKind::choice: {
            // A choice between "true" and "false" is a TOML boolean.
            if (const auto* b = node.as_boolean();
                b && std::find(key.choices.begin(), key.choices.end(), "true") != key.choices.end())
                return std::string(b->get() ? "true" : "false");
            const auto* s = node.as_string();
            if (!s)
                return wrong_type();
            const std::string& value = s->get();
            if (std::find(key.choices.begin(), key.choices.end(), value) != key.choices.end())
                return value;
            std::string message =
                "got " + describe_node(node) + ", expected " + describe_expected(key);
            std::optional<std::size_t> best;
            std::string hit;
            for (const auto& choice : key.choices) {
                const auto d = closeness(value, choice);
                if (d && (!best || *d < *best)) {
                    best = d;
                    hit = choice;
                }
            }
            if (best)
                message += "; did you mean \"" + hit + "\"?";
            return fail(message);
        }
        }
        return wrong_type();
    }

    static std::string unit_suffix(const SchemaKey& key) {
        return key.unit.symbol.empty() ? std::string{} : " (" + std::string(key.unit.symbol) + ")";
    }

    // A value many orders of magnitude outside a physical range is most likely in another
    // unit (84e9 for 84 GPa): say so.
    static std::string unit_slip_hint(const SchemaKey& key, double x) {
        if (key.unit.symbol.empty() || !key.lower || !key.upper)
            return {};
        double factor = 0.0;
        if (x > key.upper->value && key.upper->value > 0.0)
            factor = x / key.upper->value;
        else if (x > 0.0 && x < key.lower->value)
            factor = key.lower->value / x;
        if (factor < 1e3)
            return {};
        return fmt::format(
            "; that is about 1e{:.0f} times outside the physical range: is it in {}?",
            std::floor(std::log10(factor)), key.unit.symbol);
    }
    static bool in_range(const SchemaKey& key, double x) {
        if (key.lower && (key.lower->inclusive ? x < key.lower->value : x <= key.lower->value))
            return false;
        if (key.upper && (key.upper->inclusive ? x > key.upper->value : x >= key.upper->value))
            return false;
        return true;
    }

    // Pass 3: required keys that are absent.
    void check_missing() {
        for (const auto& key : schema_.keys) {
            if (given_.count(key.path))
                continue;
            const std::string where = table_label(key.table());
            std::string why;
            if (key.presence.kind == Presence::Kind::required)
                why = "missing required key " + where;
            else if (key.presence.kind == Presence::Kind::when && condition_value(key) &&
                     condition_holds(key))
                why = "missing key " + where + ", required when " + key.presence.key + " = \"" +
                      key.presence.value + "\"";
            else
                continue;
            report(0, key.path, why + "; expected " + describe_expected(key) + ". " + key.doc);
        }
    }

    // Pass 4: constraints between keys whose values are all valid.
    void check_rules() {
        const RuleInput input{config_, [this](std::string_view path) { return usable(path); }};
        for (const auto& rule : schema_.rules) {
            if (!std::all_of(rule.keys.begin(), rule.keys.end(),
                             [&](const std::string& path) { return usable(path); }))
                continue;
            for (auto& violation : rule.check(input))
                report(line_of(violation.key), violation.key, std::move(violation.message));
        }
    }
};

// "4 MiB", "50.3 MiB", "812 KiB", "17 bytes".
std::string byte_size(std::uintmax_t bytes) {
    constexpr double kib = 1024.0, mib = 1024.0 * 1024.0;
    const auto b = static_cast<double>(bytes);
    if (b >= mib)
        return format_number(b / mib, 3) + " MiB";
    if (b >= kib)
        return format_number(b / kib, 3) + " KiB";
    return std::to_string(bytes) + " bytes";
}

std::string too_large_message(std::string size) {
    std::string out = "the case file is ";
    out += size;
    out += ", over the limit of ";
    out += byte_size(max_case_file_bytes);
    out += " for a case file (max_case_file_bytes; a case file is a few KiB of TOML): is "
           "this the right file?";
    return out;
}

// Refusals before parsing: too large, not UTF-8 TOML text, or text the TOML library
// cannot read safely (case_text_screen.hpp).
void check_is_case_text(const std::string& text, const std::string& file_name) {
    if (text.size() > max_case_file_bytes)
        throw InputError({InputIssue{file_name, 0, "", too_large_message(byte_size(text.size()))}});
    if (auto problem = screen_case_text(text))
        throw InputError({InputIssue{file_name, problem->line, "", std::move(problem->message)}});
}

} // namespace

CaseOverride parse_case_override(const std::string& assignment) {
    const auto eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0)
        throw InputError({InputIssue{"--set", 0, assignment,
                                     "expected KEY=VALUE, e.g. fluid.viscosity_pa_s=0.1"}});
    const auto trim = [](std::string text) {
        const auto first = text.find_first_not_of(" \t");
        const auto last = text.find_last_not_of(" \t");
        return first == std::string::npos ? std::string{} : text.substr(first, last - first + 1);
    };
    return {trim(assignment.substr(0, eq)), trim(assignment.substr(eq + 1))};
}

CaseConfig parse_case_text(const std::string& text, const std::string& file_name,
                           const std::vector<CaseOverride>& overrides) {
    check_is_case_text(text, file_name);
    return Loader(file_name).run(text, overrides);
}

CaseConfig load_case_file(const std::string& path, const std::vector<CaseOverride>& overrides) {
    const auto fail = [&](const std::string& message) {
        throw InputError({InputIssue{path, 0, "", message}});
    };
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status))
        fail("cannot open the case file: no such file");
    if (std::filesystem::is_directory(status))
        fail("cannot open the case file: it is a directory");
    if (std::filesystem::is_regular_file(status)) {
        const auto size = std::filesystem::file_size(path, ec);
        if (!ec && size > max_case_file_bytes)
            fail(too_large_message(byte_size(size)));
    }
    std::ifstream in(path, std::ios::binary);
    if (!in)
        fail(std::string("cannot open the case file: ") + std::strerror(errno));
    // Read at most the limit (and one chunk): a device or a pipe may never end.
    std::string text;
    std::array<char, 1 << 16> chunk;
    while (in.read(chunk.data(), chunk.size()) || in.gcount() > 0) {
        text.append(chunk.data(), static_cast<std::size_t>(in.gcount()));
        if (text.size() > max_case_file_bytes)
            fail(too_large_message("more than " + byte_size(max_case_file_bytes)));
    }
    if (in.bad())
        fail("cannot read the case file");
    return parse_case_text(text, path, overrides);
}

} // namespace hfdem
