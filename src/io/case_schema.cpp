#include "io/case_schema.hpp"

#include "core/enum_names.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <sstream>
#include <utility>

namespace hfdem {

// ---------------------------------------------------------------------------------
// Small helpers
// ---------------------------------------------------------------------------------

std::string SchemaKey::table() const {
    const auto dot = path.rfind('.');
    return dot == std::string::npos ? std::string{} : path.substr(0, dot);
}

std::string SchemaKey::name() const {
    const auto dot = path.rfind('.');
    return dot == std::string::npos ? path : path.substr(dot + 1);
}

const SchemaKey* CaseSchema::find_key(std::string_view path) const {
    for (const auto& key : keys)
        if (key.path == path)
            return &key;
    return nullptr;
}

const SchemaTable* CaseSchema::find_table(std::string_view name) const {
    for (const auto& table : tables)
        if (table.name == name)
            return &table;
    return nullptr;
}

namespace {

std::string chars_to_string(double value, int significant) {
    std::array<char, 64> buffer{};
    const auto result = significant > 0
                            ? std::to_chars(buffer.data(), buffer.data() + buffer.size(), value,
                                            std::chars_format::general, significant)
                            : std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
    std::string text(buffer.data(), result.ptr);
    // 1e-06 -> 1e-6, 1e+09 -> 1e9
    const auto e = text.find('e');
    if (e != std::string::npos) {
        std::string mantissa = text.substr(0, e);
        std::string exponent = text.substr(e + 1);
        std::string sign;
        if (!exponent.empty() && (exponent[0] == '+' || exponent[0] == '-')) {
            if (exponent[0] == '-')
                sign = "-";
            exponent.erase(0, 1);
        }
        exponent.erase(0, std::min(exponent.find_first_not_of('0'), exponent.size() - 1));
        text = mantissa + "e" + sign + exponent;
    }
    return text;
}

// A value in the unit of the file from its SI value. Units whose factor is 1/n for an
// integer n (mm: 1/1000) divide/multiply by n, which keeps 0.5 mm -> 5e-4 m exact.
double reciprocal_integer(double factor) {
    const double r = 1.0 / factor;
    const double n = std::round(r);
    return std::abs(r - n) <= 1e-9 * n ? n : 0.0;
}

} // namespace

double unit_to_si(double value, const Unit& unit) {
    if (unit.to_si < 1.0) {
        const double n = reciprocal_integer(unit.to_si);
        if (n > 0.0)
            return value / n;
    }
    return value * unit.to_si;
}

double unit_from_si(double value, const Unit& unit) {
    if (unit.to_si < 1.0) {
        const double n = reciprocal_integer(unit.to_si);
        if (n > 0.0)
            return value * n;
    }
    return value / unit.to_si;
}

std::string format_number(double value, int significant) {
    return chars_to_string(value, significant);
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
    // Optimal string alignment: insertions, deletions, substitutions, transpositions.
    std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
    for (std::size_t i = 0; i <= a.size(); ++i)
        d[i][0] = i;
    for (std::size_t j = 0; j <= b.size(); ++j)
        d[0][j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
            d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
                d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
        }
    }
    return d[a.size()][b.size()];
}

std::string describe_range(const SchemaKey& key) {
    const auto number = [&](double v) {
        return key.kind == ValueKind::integer ? std::to_string(static_cast<std::int64_t>(v))
                                              : format_number(v);
    };
    if (key.lower && key.upper)
        return number(key.lower->value) + (key.lower->inclusive ? " <= " : " < ") + "value" +
               (key.upper->inclusive ? " <= " : " < ") + number(key.upper->value);
    if (key.lower)
        return std::string("value") + (key.lower->inclusive ? " >= " : " > ") +
               number(key.lower->value);
    if (key.upper)
        return std::string("value") + (key.upper->inclusive ? " <= " : " < ") +
               number(key.upper->value);
    return {};
}

std::string describe_expected(const SchemaKey& key) {
    const std::string unit =
        key.unit.symbol.empty() ? std::string{} : " (" + std::string(key.unit.symbol) + ")";
    switch (key.kind) {
    case ValueKind::real:
        return "a number" + unit;
    case ValueKind::integer:
        return "an integer" + unit;
    case ValueKind::text:
        return "a string";
    case ValueKind::choice: {
        std::string list;
        for (std::size_t i = 0; i < key.choices.size(); ++i)
            list += (i == 0                        ? ""
                     : i + 1 == key.choices.size() ? " or "
                                                   : ", ") +
                    ("\"" + key.choices[i] + "\"");
        return "one of " + list;
    }
    }
    return {};
}

std::string describe_default(const SchemaKey& key) {
    switch (key.presence.kind) {
    case Presence::Kind::required:
        return "required";
    case Presence::Kind::when:
        return "required when " + key.presence.key + " = \"" + key.presence.value +
               "\", not allowed otherwise";
    case Presence::Kind::optional:
        break;
    }
    if (!key.presence.default_note.empty())
        return key.presence.default_note;
    const CaseConfig defaults;
    const auto value = key.fetch(defaults);
    if (!value)
        return "unset";
    if (const auto* real = std::get_if<double>(&*value))
        return chars_to_string(unit_from_si(*real, key.unit), 12);
    if (const auto* integer = std::get_if<std::int64_t>(&*value))
        return std::to_string(*integer);
    return "\"" + std::get<std::string>(*value) + "\"";
}

// ---------------------------------------------------------------------------------
// Building rows
// ---------------------------------------------------------------------------------

namespace {

namespace units {
constexpr Unit none{"", 1.0};
constexpr Unit mm{"mm", 1e-3};
constexpr Unit m{"m", 1.0};
constexpr Unit gpa{"GPa", 1e9};
constexpr Unit mpa{"MPa", 1e6};
constexpr Unit kg_per_m3{"kg/m^3", 1.0};
constexpr Unit per_s{"1/s", 1.0};
constexpr Unit s{"s", 1.0};
constexpr Unit steps{"steps", 1.0};
constexpr Unit pa_s{"Pa s", 1.0};
constexpr Unit m_per_s{"m/s", 1.0};
constexpr Unit mpa_per_s{"MPa/s", 1e6};
} // namespace units

struct Range {
    std::optional<Bound> lower;
    std::optional<Bound> upper;
};
Bound gt(double v) {
    return {v, false};
}
Bound ge(double v) {
    return {v, true};
}
Bound lt(double v) {
    return {v, false};
}
Bound le(double v) {
    return {v, true};
}

Presence optional_key() {
    return {};
}
Presence optional_key(std::string note) {
    Presence p;
    p.default_note = std::move(note);
    return p;
}
Presence required_key() {
    Presence p;
    p.kind = Presence::Kind::required;
    return p;
}
Presence required_when(std::string key, std::string value) {
    Presence p;
    p.kind = Presence::Kind::when;
    p.key = std::move(key);
    p.value = std::move(value);
    return p;
}

void assign(double& field, const SchemaValue& v) {
    field = std::get<double>(v);
}
void assign(std::optional<double>& field, const SchemaValue& v) {
    field = std::get<double>(v);
}
void assign(std::int64_t& field, const SchemaValue& v) {
    field = std::get<std::int64_t>(v);
}
void assign(std::uint64_t& field, const SchemaValue& v) {
    field = static_cast<std::uint64_t>(std::get<std::int64_t>(v)); // the range keeps it >= 0
}
void assign(std::string& field, const SchemaValue& v) {
    field = std::get<std::string>(v);
}

std::optional<SchemaValue> read(const double& field) {
    return field;
}
std::optional<SchemaValue> read(const std::optional<double>& field) {
    if (field)
        return *field;
    return std::nullopt;
}
std::optional<SchemaValue> read(const std::int64_t& field) {
    return field;
}
std::optional<SchemaValue> read(const std::uint64_t& field) {
    return static_cast<std::int64_t>(field);
}
std::optional<SchemaValue> read(const std::string& field) {
    return field;
}

// `access` is a generic lambda returning a reference to the field, e.g.
//   [](auto& c) -> auto& { return c.rock.density; }
template <class Access>
SchemaKey field_key(std::string path, ValueKind kind, Unit unit, Range range, Presence presence,
                    std::string doc, Access access) {
    SchemaKey key;
    key.path = std::move(path);
    key.kind = kind;
    key.unit = unit;
    key.lower = range.lower;
    key.upper = range.upper;
    key.presence = std::move(presence);
    key.doc = std::move(doc);
    key.store = [access](CaseConfig& c, const SchemaValue& v) { assign(access(c), v); };
    key.fetch = [access](const CaseConfig& c) { return read(access(c)); };
    return key;
}

template <class Access>
SchemaKey real(std::string path, Unit unit, Range range, Presence presence, std::string doc,
               Access access) {
    return field_key(std::move(path), ValueKind::real, unit, range, std::move(presence),
                     std::move(doc), access);
}

template <class Access>
SchemaKey integer(std::string path, Unit unit, Range range, Presence presence, std::string doc,
                  Access access) {
    return field_key(std::move(path), ValueKind::integer, unit, range, std::move(presence),
                     std::move(doc), access);
}

template <class Access>
SchemaKey text(std::string path, Presence presence, std::string doc, Access access) {
    return field_key(std::move(path), ValueKind::text, units::none, {}, std::move(presence),
                     std::move(doc), access);
}

// A string naming one value of an enum.
template <class Enum, class Access>
SchemaKey choice(std::string path, std::vector<std::pair<std::string, Enum>> options,
                 Presence presence, std::string doc, Access access) {
    SchemaKey key;
    key.path = std::move(path);
    key.kind = ValueKind::choice;
    key.presence = std::move(presence);
    key.doc = std::move(doc);
    for (const auto& option : options)
        key.choices.push_back(option.first);
    key.store = [access, options](CaseConfig& c, const SchemaValue& v) {
        for (const auto& [name, value] : options)
            if (name == std::get<std::string>(v))
                access(c) = value;
    };
    key.fetch = [access, options](const CaseConfig& c) -> std::optional<SchemaValue> {
        for (const auto& [name, value] : options)
            if (value == access(c))
                return name;
        return std::nullopt;
    };
    return key;
}

const char* outline_name(SpecimenShape::Outline outline) {
    return outline == SpecimenShape::Outline::disc ? "disc" : "rectangle";
}

// ---------------------------------------------------------------------------------
// Consistency rules
// ---------------------------------------------------------------------------------

// Derived values (a tenth of a dimension) are rounded: 5.000000000000001 reads 5.
std::string mm_text(double metres) {
    return format_number(unit_from_si(metres, units::mm), 12);
}

// The smallest dimension of the outline (m), when the keys that give it are usable.
std::optional<double> smallest_dimension(const RuleInput& in) {
    const auto& shape = in.config.packing.shape;
    if (shape.outline == SpecimenShape::Outline::disc) {
        if (!in.usable("specimen.diameter_mm"))
            return std::nullopt;
        return shape.diameter;
    }
    if (!in.usable("specimen.width_mm") || !in.usable("specimen.height_mm"))
        return std::nullopt;
    return std::min(shape.width, shape.height);
}

std::vector<ConsistencyRule> make_rules() {
    std::vector<ConsistencyRule> rules;
    rules.push_back({{"scenario", "specimen.outline"},
                     "`scenario = \"ucs\"` needs `specimen.outline = \"rectangle\"`; `scenario = "
                     "\"brazilian\"` needs `specimen.outline = \"disc\"`.",
                     [](const RuleInput& in) -> std::vector<RuleViolation> {
                         const auto needed = in.config.scenario == ScenarioKind::brazilian
                                                 ? SpecimenShape::Outline::disc
                                                 : SpecimenShape::Outline::rectangle;
                         if (in.config.packing.shape.outline == needed)
                             return {};
                         return {{"specimen.outline",
                                  std::string("got \"") +
                                      outline_name(in.config.packing.shape.outline) +
                                      "\", expected \"" + outline_name(needed) + "\": scenario \"" +
                                      scenario_name(in.config.scenario) + "\" needs a " +
                                      outline_name(needed) + " specimen"}};
                     }});
    rules.push_back({{"fluid.flow_interval_steps", "fluid.scheme"},
                     "`fluid.flow_interval_steps > 1` needs `fluid.scheme = \"implicit\"` (the "
                     "explicit scheme is stable only below V_r / (K_f sum C)).",
                     [](const RuleInput& in) -> std::vector<RuleViolation> {
                         if (in.config.fluid.flow_interval_steps <= 1 ||
                             in.config.fluid.solver.scheme == FluidScheme::implicit_euler)
                             return {};
                         return {{"fluid.flow_interval_steps",
                                  "got " + std::to_string(in.config.fluid.flow_interval_steps) +
                                      " with fluid.scheme = \"explicit\", expected 1: a "
                                      "flow step k times longer is stable only with the "
                                      "implicit scheme"}};
                     }});
    rules.push_back(
        {{"time.step_estimate", "damping.scheme", "damping.sweep"},
         "`time.step_estimate = \"spectral\"` needs `damping.scheme = "
         "\"pairwise_implicit\"` with `damping.sweep = \"symmetric\"` (the other "
         "schemes' limits involve the dashpots, and the forward sweep can be "
         "unstable below the springs' limit).",
         [](const RuleInput& in) -> std::vector<RuleViolation> {
             if (in.config.time.step_estimate != TimeStepEstimate::spectral ||
                 damping_keeps_springs_limit(in.config.damping))
                 return {};
             return {{"time.step_estimate",
                      "got \"spectral\" with damping.scheme = \"" +
                          std::string(name_of(dashpot_scheme_names, in.config.damping.scheme)) +
                          "\" and damping.sweep = \"" +
                          std::string(name_of(dashpot_sweep_names, in.config.damping.sweep)) +
                          "\", expected \"auto\" or \"row_sum\", or the "
                          "pairwise_implicit scheme in the symmetric sweep: the "
                          "spectral estimate is the springs' undamped limit, which "
                          "only that damping keeps"}};
         }});
    rules.push_back({{"specimen.radius_min_mm", "specimen.radius_max_mm"},
                     "`specimen.radius_min_mm < specimen.radius_max_mm`.",
                     [](const RuleInput& in) -> std::vector<RuleViolation> {
                         const auto& p = in.config.packing;
                         if (p.radius_min < p.radius_max)
                             return {};
                         return {
                             {"specimen.radius_min_mm",
                              "got radius_min_mm = " + mm_text(p.radius_min) +
                                  ", expected it below radius_max_mm = " + mm_text(p.radius_max)}};
                     }});
    rules.push_back(
        {{"specimen.outline", "specimen.radius_max_mm"},
         "`specimen.radius_max_mm` is below a tenth of the smallest specimen dimension (the "
         "smaller of width and height, or the diameter).",
         [](const RuleInput& in) -> std::vector<RuleViolation> {
             const auto smallest = smallest_dimension(in);
             const double r_max = in.config.packing.radius_max;
             if (!smallest || 10.0 * r_max < *smallest)
                 return {};
             return {{"specimen.radius_max_mm",
                      "got " + mm_text(r_max) +
                          ", expected less than a tenth of the smallest specimen dimension (" +
                          mm_text(*smallest) + " mm), i.e. below " + mm_text(0.1 * *smallest) +
                          " mm"}};
         }});
    rules.push_back(
        {{"specimen.outline", "specimen.borehole_diameter_mm"},
         "`specimen.borehole_diameter_mm` is below half the smallest specimen dimension.",
         [](const RuleInput& in) -> std::vector<RuleViolation> {
             const auto smallest = smallest_dimension(in);
             const double borehole = in.config.packing.shape.borehole_diameter;
             if (!smallest || 2.0 * borehole < *smallest)
                 return {};
             return {{"specimen.borehole_diameter_mm",
                      "got " + mm_text(borehole) +
                          ", expected less than half the smallest specimen dimension (" +
                          mm_text(*smallest) + " mm), i.e. below " + mm_text(0.5 * *smallest) +
                          " mm"}};
         }});
    rules.push_back(
        {{"loading.elastic_fit_low", "loading.elastic_fit_high"},
         "`loading.elastic_fit_low < loading.elastic_fit_high`.",
         [](const RuleInput& in) -> std::vector<RuleViolation> {
             const auto& l = in.config.loading;
             if (l.elastic_fit_low < l.elastic_fit_high)
                 return {};
             return {{"loading.elastic_fit_low", "got " + format_number(l.elastic_fit_low) +
                                                     ", expected it below elastic_fit_high = " +
                                                     format_number(l.elastic_fit_high)}};
         }});
    rules.push_back(
        {{"scenario", "fluid.separation_limit_fraction", "numerics.neighbour_skin_fraction"},
         "`fluid.separation_limit_fraction <= numerics.neighbour_skin_fraction` in a scenario "
         "with fluid: an adjoining pair must never leave the neighbour list.",
         [](const RuleInput& in) -> std::vector<RuleViolation> {
             if (!scenario_has_fluid(in.config.scenario))
                 return {};
             const double g = in.config.fluid.separation_limit_fraction;
             const double skin = in.config.numerics.neighbour_skin_fraction;
             if (g <= skin)
                 return {};
             return {{"fluid.separation_limit_fraction", "got " + format_number(g) +
                                                             ", expected at most "
                                                             "numerics.neighbour_skin_fraction = " +
                                                             format_number(skin)}};
         }});
    rules.push_back(
        {{"confinement.stress_x_mpa", "confinement.stress_y_mpa"},
         "`confinement.stress_x_mpa` and `confinement.stress_y_mpa` are both 0 (no walls) or "
         "both positive.",
         [](const RuleInput& in) -> std::vector<RuleViolation> {
             const auto& c = in.config.confinement;
             if ((c.stress_x > 0.0) == (c.stress_y > 0.0))
                 return {};
             return {{c.stress_x > 0.0 ? "confinement.stress_y_mpa" : "confinement.stress_x_mpa",
                      "got 0 while the other axis is confined, expected a positive stress "
                      "(servo walls hold all four sides)"}};
         }});
    rules.push_back(
        {{"scenario", "fluid.boundary.left", "fluid.boundary.right", "fluid.boundary.bottom",
          "fluid.boundary.top", "fluid.boundary.left_pressure_mpa",
          "fluid.boundary.right_pressure_mpa"},
         "`scenario = \"permeability\"` needs the left and right sides at fixed pressures, the "
         "left one higher, and the bottom and top sides no_flow.",
         [](const RuleInput& in) -> std::vector<RuleViolation> {
             if (in.config.scenario != ScenarioKind::permeability)
                 return {};
             const auto& b = in.config.fluid.boundaries;
             std::vector<RuleViolation> out;
             const char* names[4] = {"left", "right", "bottom", "top"};
             for (int side = 0; side < 4; ++side) {
                 const auto want =
                     side < 2 ? FluidBoundaryKind::fixed_pressure : FluidBoundaryKind::no_flow;
                 if (b[static_cast<std::size_t>(side)].kind != want)
                     out.push_back({std::string("fluid.boundary.") + names[side],
                                    std::string("expected \"") +
                                        (side < 2 ? "fixed_pressure" : "no_flow") +
                                        "\": the permeability test drives flow from the left "
                                        "side to the right one between sealed sides"});
             }
             if (out.empty() && !(b[0].pressure > b[1].pressure))
                 out.push_back({"fluid.boundary.left_pressure_mpa",
                                "got " + format_number(b[0].pressure / 1e6) +
                                    " MPa, expected it above right_pressure_mpa = " +
                                    format_number(b[1].pressure / 1e6) +
                                    " MPa (inlet on the left)"});
             return out;
         }});
    rules.push_back(
        {{"scenario", "specimen.outline", "specimen.borehole_diameter_mm"},
         "`scenario = \"hydrofrac\"` needs a rectangle with a borehole "
         "(`specimen.borehole_diameter_mm` > 0).",
         [](const RuleInput& in) -> std::vector<RuleViolation> {
             if (in.config.scenario != ScenarioKind::hydrofrac)
                 return {};
             const auto& shape = in.config.packing.shape;
             if (shape.outline != SpecimenShape::Outline::rectangle)
                 return {{"specimen.outline", "expected \"rectangle\": the hydraulic fracturing "
                                              "test confines a rectangle between four walls"}};
             if (!(shape.borehole_diameter > 0.0))
                 return {{"specimen.borehole_diameter_mm",
                          "got 0, expected a positive diameter: the hydraulic fracturing test "
                          "injects into the borehole"}};
             return {};
         }});
    return rules;
}

// ---------------------------------------------------------------------------------
// The table
// ---------------------------------------------------------------------------------

CaseSchema make_schema() {
    using units::gpa, units::mm, units::mpa, units::none;
    CaseSchema s;

    s.tables = {
        {"", "Top level", "What to run."},
        {"specimen", "[specimen]",
         "The specimen outline and its constructive packing (spec section 7)."},
        {"rock", "[rock]", "Micro-parameters of the rock (spec Table 1). All optional."},
        {"wall", "[wall]", "The rigid walls and platens (spec section 4, wall law). All optional."},
        {"damping", "[damping]", "Viscous dashpots at bonds and contacts (spec E13)."},
        {"loading", "[loading]",
         "Platen loading of the calibration tests (spec section 12): the platens close at a "
         "constant strain rate."},
        {"time", "[time]", "Time integration (spec section 5)."},
        {"output", "[output]", "What is written and how often."},
        {"numerics", "[numerics]", "Numerical parameters that do not change the model."},
        {"fluid", "[fluid]",
         "The fluid of the channel-domain model (spec section 8, docs/fluid-model.md): "
         "channel law, fluid, inventory and the pressure scheme. Used by the permeability "
         "and hydrofrac scenarios."},
        {"fluid.boundary", "[fluid.boundary]",
         "The reservoir of each specimen side: `no_flow` (sealed) or `fixed_pressure` "
         "(held at `SIDE_pressure_mpa`). Default: every side drained at 0 MPa."},
        {"confinement", "[confinement]",
         "Servo walls on all four sides bring the specimen to these stresses before the "
         "test (spec section 6); both 0 (the default) leaves it unconfined, without walls."},
        {"permeability", "[permeability]",
         "The permeability test (spec section 12): steady flow from the left to the right "
         "side, k = Q mu W / (H t (P_in - P_out)) (E26)."},
        {"injection", "[injection]",
         "Hydraulic fracturing (spec section 10, docs/hydrofrac.md): the borehole is pumped "
         "at the constant rate Q_in = R V_b / K_f until a stop criterion holds."},
        {"checkpoint", "[checkpoint]",
         "Periodic checkpoints to `OUT/checkpoint.bin`, from which `hfdem run --resume` "
         "continues (docs/long-runs.md). A checkpoint is also written at the end and when the "
         "run is interrupted. They never change the results and are not part of the case's "
         "fingerprint, so a resumed run may use other intervals."},
    };

    auto& k = s.keys;
    // Top level
    k.push_back(choice<ScenarioKind>(
        "scenario",
        {{scenario_name(ScenarioKind::ucs), ScenarioKind::ucs},
         {scenario_name(ScenarioKind::brazilian), ScenarioKind::brazilian},
         {scenario_name(ScenarioKind::permeability), ScenarioKind::permeability},
         {scenario_name(ScenarioKind::hydrofrac), ScenarioKind::hydrofrac}},
        required_key(),
        "Which test to run: uniaxial compression between platens, the Brazilian test (a "
        "disc between two platens), the permeability test (steady flow across a "
        "rectangle), or hydraulic fracturing (injection into the borehole of a confined "
        "specimen, docs/hydrofrac.md).",
        [](auto& c) -> auto& { return c.scenario; }));
    k.push_back(text(
        "title", optional_key(), "A free label for the case, copied into the outputs.",
        [](auto& c) -> auto& { return c.title; }));

    // [specimen]
    k.push_back(choice<SpecimenShape::Outline>(
        "specimen.outline",
        {{"rectangle", SpecimenShape::Outline::rectangle}, {"disc", SpecimenShape::Outline::disc}},
        required_key(), "Shape of the specimen: a rectangle [0, width] x [0, height] or a disc.",
        [](auto& c) -> auto& { return c.packing.shape.outline; }));
    k.push_back(real(
        "specimen.width_mm", mm, {gt(0.0), le(1e5)}, required_when("specimen.outline", "rectangle"),
        "Width of a rectangular specimen (along x).",
        [](auto& c) -> auto& { return c.packing.shape.width; }));
    k.push_back(real(
        "specimen.height_mm", mm, {gt(0.0), le(1e5)},
        required_when("specimen.outline", "rectangle"),
        "Height of a rectangular specimen (along y, the loading axis of the UCS "
        "test).",
        [](auto& c) -> auto& { return c.packing.shape.height; }));
    k.push_back(real(
        "specimen.diameter_mm", mm, {gt(0.0), le(1e5)}, required_when("specimen.outline", "disc"),
        "Diameter of a disc specimen.", [](auto& c) -> auto& { return c.packing.shape.diameter; }));
    k.push_back(real(
        "specimen.borehole_diameter_mm", mm, {ge(0.0), le(1e4)}, optional_key(),
        "Diameter of a central circular borehole (the inner envelope of its ring "
        "of particles); 0 means no borehole.",
        [](auto& c) -> auto& { return c.packing.shape.borehole_diameter; }));
    k.push_back(real(
        "specimen.radius_min_mm", mm, {ge(1e-3), le(1e3)}, required_key(),
        "Smallest particle radius r_min; radii are drawn uniformly in [r_min, "
        "r_max].",
        [](auto& c) -> auto& { return c.packing.radius_min; }));
    k.push_back(real(
        "specimen.radius_max_mm", mm, {ge(1e-3), le(1e3)}, required_key(),
        "Largest particle radius r_max.", [](auto& c) -> auto& { return c.packing.radius_max; }));
    k.push_back(integer(
        "specimen.seed", none, {ge(0.0), {}}, optional_key(),
        "Seed of the packing's random generator: the same seed gives the same "
        "specimen.",
        [](auto& c) -> auto& { return c.packing.seed; }));
    k.push_back(choice<BoreholeRingSize>(
        "specimen.borehole_ring",
        {{"mean_radius", BoreholeRingSize::mean_radius},
         {"min_radius", BoreholeRingSize::min_radius}},
        optional_key(),
        "The borehole ring's equal disks: \"mean_radius\", the count whose radius is closest "
        "to (r_min + r_max) / 2, or \"min_radius\", the smallest radius >= r_min (the finest "
        "ring); docs/packing.md, \"Ring radius\".",
        [](auto& c) -> auto& { return c.packing.ring_size; }));
    k.push_back(real(
        "specimen.contact_tolerance_mm", mm, {gt(0.0), le(1.0)}, optional_key(),
        "Two particles touch (and are bonded) when their gap is below this.",
        [](auto& c) -> auto& { return c.packing.contact_tolerance; }));

    // [rock]
    k.push_back(real(
        "rock.density_kg_m3", units::kg_per_m3, {ge(100.0), le(3e4)}, optional_key(),
        "Particle density rho.", [](auto& c) -> auto& { return c.rock.density; }));
    k.push_back(real(
        "rock.young_modulus_gpa", gpa, {ge(1e-3), le(2e3)}, optional_key(),
        "Particle Young's modulus E_p, sets the bond and contact normal stiffness "
        "(E4).",
        [](auto& c) -> auto& { return c.rock.young_modulus; }));
    k.push_back(real(
        "rock.stiffness_ratio", none, {gt(0.0), le(10.0)}, optional_key(),
        "Shear to normal stiffness ratio alpha = k_s / k_n (E4).",
        [](auto& c) -> auto& { return c.rock.stiffness_ratio; }));
    k.push_back(real(
        "rock.friction", none, {ge(0.0), le(10.0)}, optional_key(),
        "Friction coefficient mu_p = tan(phi_p) of unbonded particle contacts.",
        [](auto& c) -> auto& { return c.rock.friction; }));
    k.push_back(real(
        "rock.poisson_ratio", none, {ge(0.0), lt(0.5)}, optional_key(),
        "Particle Poisson's ratio nu_p; enters the wall law only.",
        [](auto& c) -> auto& { return c.rock.poisson_ratio; }));
    k.push_back(real(
        "rock.tensile_strength_mpa", mpa, {gt(0.0), le(1e7)}, optional_key(),
        "Bond tensile strength sigma_c (E9).",
        [](auto& c) -> auto& { return c.rock.tensile_strength; }));
    k.push_back(real(
        "rock.shear_strength_mpa", mpa, {gt(0.0), le(1e7)}, optional_key(),
        "Bond shear strength tau_c (E10).",
        [](auto& c) -> auto& { return c.rock.shear_strength; }));
    k.push_back(real(
        "rock.thickness_m", units::m, {gt(0.0), le(100.0)}, optional_key(),
        "Out-of-plane thickness t of the 2D specimen.",
        [](auto& c) -> auto& { return c.rock.thickness; }));

    // [wall]
    k.push_back(real(
        "wall.young_modulus_gpa", gpa, {ge(1e-3), le(1e4)}, optional_key(),
        "Young's modulus E_w of the walls and platens.",
        [](auto& c) -> auto& { return c.wall.young_modulus; }));
    k.push_back(real(
        "wall.poisson_ratio", none, {ge(0.0), lt(0.5)}, optional_key(),
        "Poisson's ratio nu_w of the walls and platens.",
        [](auto& c) -> auto& { return c.wall.poisson_ratio; }));
    k.push_back(real(
        "wall.friction", none, {ge(0.0), le(10.0)}, optional_key(),
        "Friction coefficient mu_w = tan(phi_w) between particles and walls.",
        [](auto& c) -> auto& { return c.wall.friction; }));

    // [damping]
    k.push_back(real(
        "damping.beta", none, {ge(0.0), le(100.0)}, optional_key(),
        "Dashpot factor: C_n = beta * 2 sqrt(m_ij k_n) (E13); 1 reproduces the "
        "source, 0 switches the dashpots off.",
        [](auto& c) -> auto& { return c.damping.beta; }));
    k.push_back(choice<DashpotScheme>(
        "damping.scheme", {dashpot_scheme_names.begin(), dashpot_scheme_names.end()},
        optional_key(),
        "Integration of the dashpots: semi_implicit takes their pull on each spin on "
        "the new spin (the spins no longer limit the step, which grows several "
        "times); lagged puts all on the lagged velocity (the plain explicit scheme "
        "and its small step); pairwise_implicit applies each pair's dashpots by "
        "backward Euler after the springs (no dashpot limits the step).",
        [](auto& c) -> auto& { return c.damping.scheme; }));
    k.push_back(choice<DashpotSweep>(
        "damping.sweep", {dashpot_sweep_names.begin(), dashpot_sweep_names.end()}, optional_key(),
        "Order of the pairwise_implicit scheme's dashpot sweep: symmetric sweeps the "
        "pairs forward and then in reverse, each pass taking the square root of a pair's "
        "backward-Euler factor (stable up to the springs' limit); forward sweeps them "
        "once (half the work, but it can be unstable below that limit near free edges; "
        "docs/damping-and-time-step.md).",
        [](auto& c) -> auto& { return c.damping.sweep; }));

    // [loading]
    k.push_back(real(
        "loading.strain_rate_per_s", units::per_s, {gt(0.0), le(1e4)}, optional_key(),
        "Platen closing speed divided by the specimen height (or diameter).",
        [](auto& c) -> auto& { return c.loading.strain_rate; }));
    k.push_back(real(
        "loading.max_strain", none, {gt(0.0), lt(0.5)}, optional_key(),
        "The test stops when the axial strain reaches this.",
        [](auto& c) -> auto& { return c.loading.max_strain; }));
    k.push_back(real(
        "loading.stop_fraction_of_peak", none, {gt(0.0), lt(1.0)}, optional_key(),
        "The test stops once the stress has fallen below this fraction of its "
        "peak.",
        [](auto& c) -> auto& { return c.loading.stop_fraction_of_peak; }));
    k.push_back(real(
        "loading.stop_strain_beyond_peak", none, {ge(0.0), le(10.0)}, optional_key(),
        "... and only once the axial strain exceeds the peak strain by this "
        "fraction, so a local break at a platen contact does not end the test.",
        [](auto& c) -> auto& { return c.loading.stop_strain_beyond_peak; }));
    k.push_back(real(
        "loading.elastic_fit_low", none, {ge(0.0), lt(1.0)}, optional_key(),
        "E and nu are the secant between these two fractions of the peak stress "
        "(pre-peak branch): the lower one.",
        [](auto& c) -> auto& { return c.loading.elastic_fit_low; }));
    k.push_back(real(
        "loading.elastic_fit_high", none, {gt(0.0), lt(1.0)}, optional_key(),
        "The upper fraction of the peak stress of the elastic fit.",
        [](auto& c) -> auto& { return c.loading.elastic_fit_high; }));

    // [time]
    k.push_back(real(
        "time.safety_factor", none, {gt(0.0), le(1.0)}, optional_key(),
        "Applied to the automatic stable time step.",
        [](auto& c) -> auto& { return c.time.safety_factor; }));
    k.push_back(real(
        "time.time_step_s", units::s, {gt(0.0), le(1e-2)},
        optional_key("automatic (the stable step x safety_factor)"),
        "User override of the time step; must not exceed the stable step.",
        [](auto& c) -> auto& { return c.time.time_step; }));
    k.push_back(choice<TimeStepEstimate>(
        "time.step_estimate", {time_step_estimate_names.begin(), time_step_estimate_names.end()},
        optional_key(),
        "How the automatic stable step is found: row_sum bounds the springs' and dashpots' "
        "eigenvalues by Gershgorin row sums (always safe, 2-3 times below the true limit); "
        "spectral finds the springs' largest eigenvalue by Lanczos iteration (the "
        "pairwise_implicit dashpot scheme in the symmetric sweep only, 1.2-1.6 times the "
        "row-sum step); auto takes spectral where the damping allows it, row_sum otherwise.",
        [](auto& c) -> auto& { return c.time.step_estimate; }));
    k.push_back(real(
        "time.density_scaling", none, {ge(1.0), le(1e8)}, optional_key(),
        "Mass scaling factor, for quasi-static calibration tests only; reported "
        "when used.",
        [](auto& c) -> auto& { return c.time.density_scaling; }));

    // [output]
    k.push_back(integer(
        "output.interval_steps", units::steps, {ge(1.0), {}}, optional_key(),
        "A time-series row is written every this many steps.",
        [](auto& c) -> auto& { return c.output.interval_steps; }));
    k.push_back(integer(
        "output.snapshot_interval_steps", units::steps, {ge(0.0), {}}, optional_key(),
        "Hydrofrac: a ParaView snapshot every this many steps of the injection, besides "
        "the key moments (docs/hydrofrac.md); 0: none.",
        [](auto& c) -> auto& { return c.output.snapshot_interval_steps; }));
    k.push_back(real(
        "output.stress_map_spacing_mm", units::mm, {gt(0.0), le(1e4)}, optional_key(),
        "Hydrofrac: grid spacing of the stress maps stress_map_before_injection.csv and "
        "stress_map_before_initiation.csv (E22), over the specimen's outline.",
        [](auto& c) -> auto& { return c.output.stress_map_spacing; }));

    // [numerics]
    k.push_back(real(
        "numerics.neighbour_skin_fraction", none, {gt(0.0), le(2.0)}, optional_key(),
        "Verlet skin of the neighbour grid, as a fraction of r_min.",
        [](auto& c) -> auto& { return c.numerics.neighbour_skin_fraction; }));
    k.push_back(real(
        "numerics.servo_gain_fraction", none, {gt(0.0), le(1.0)}, optional_key(),
        "Servo walls: the fraction of the stiffness-limited gain.",
        [](auto& c) -> auto& { return c.numerics.servo_gain_fraction; }));
    k.push_back(real(
        "numerics.servo_max_step_fraction", none, {gt(0.0), le(0.1)}, optional_key(),
        "Servo walls: the largest wall move per step, as a fraction of r_min.",
        [](auto& c) -> auto& { return c.numerics.servo_max_step_fraction; }));
    k.push_back(integer(
        "numerics.parallel_min_items", units::none, {ge(1.0), {}}, optional_key(),
        "Loops over fewer particles or interactions than this run on one thread (a "
        "parallel region costs more than it saves below it); results never depend on it.",
        [](auto& c) -> auto& { return c.numerics.parallel_min_items; }));

    // [fluid]
    k.push_back(real(
        "fluid.zero_load_aperture_m", units::m, {ge(1e-12), le(1e-2)}, optional_key(),
        "w0: aperture of two particles that just touch (E15, E16); calibrated by the "
        "permeability test (Table 1: 7.028e-7 for model A, 5.775e-7 for model B).",
        [](auto& c) -> auto& { return c.fluid.channel.zero_load_aperture; }));
    k.push_back(real(
        "fluid.closure_stress_mpa", mpa, {gt(0.0), le(1e4)}, optional_key(),
        "sigma_0: F0 = sigma_0 D t is the compressive normal force that halves the aperture "
        "(E15).",
        [](auto& c) -> auto& { return c.fluid.channel.closure_stress; }));
    k.push_back(real(
        "fluid.viscosity_pa_s", units::pa_s, {ge(1e-6), le(1e6)}, optional_key(),
        "Dynamic viscosity mu of the fluid (E14); the reference fluids are 1e-4 and 0.1.",
        [](auto& c) -> auto& { return c.fluid.fluid.viscosity; }));
    k.push_back(real(
        "fluid.bulk_modulus_gpa", gpa, {ge(1e-4), le(1e3)}, optional_key(),
        "Bulk modulus K_f of the fluid (E17).",
        [](auto& c) -> auto& { return c.fluid.fluid.bulk_modulus; }));
    k.push_back(real(
        "fluid.porosity", none, {gt(0.0), le(1.0)}, optional_key(),
        "phi: the assumed porosity of a domain (E18); its pore capacity at switch-on is "
        "phi V_r0.",
        [](auto& c) -> auto& { return c.fluid.inventory.porosity; }));
    k.push_back(real(
        "fluid.initial_saturation", none, {ge(0.0), le(1.0)}, optional_key(),
        "S_0: every rock domain starts with V_f = S_0 phi V_r0.",
        [](auto& c) -> auto& { return c.fluid.inventory.initial_saturation; }));
    k.push_back(real(
        "fluid.floor_fraction", none, {gt(0.0), le(1.0)}, optional_key(),
        "eps: a domain's pore capacity never falls below eps phi V_r0.",
        [](auto& c) -> auto& { return c.fluid.inventory.floor_fraction; }));
    k.push_back(choice<PoreCapacity>(
        "fluid.pore_capacity",
        {{"skeleton", PoreCapacity::skeleton}, {"porosity", PoreCapacity::porosity}},
        optional_key(),
        "How a rock domain's pore capacity V_p follows its apparent volume V_r: \"skeleton\" "
        "(V_p = V_r - (1 - phi) V_r0: rigid particles, an opening is void filled one for one, "
        "as E17's dV_r) or \"porosity\" (V_p = phi V_r: the saturation E18 read literally); "
        "docs/fluid-model.md.",
        [](auto& c) -> auto& { return c.fluid.inventory.pore_capacity; }));
    k.push_back(real(
        "fluid.separation_limit_fraction", none, {ge(0.0), lt(0.8)}, optional_key(),
        "g_s / r_min: a pair stays adjoining (a channel) until its gap exceeds g_s; at most "
        "numerics.neighbour_skin_fraction.",
        [](auto& c) -> auto& { return c.fluid.separation_limit_fraction; }));
    k.push_back(choice<FluidScheme>(
        "fluid.scheme",
        {{"implicit", FluidScheme::implicit_euler}, {"explicit", FluidScheme::explicit_euler}},
        optional_key(),
        "Pressure update: backward Euler on the domain graph (stable for any aperture) or "
        "the explicit reference scheme (stable only below V_r / (K_f sum C)).",
        [](auto& c) -> auto& { return c.fluid.solver.scheme; }));
    k.push_back(choice<FluidLinearSolver>(
        "fluid.linear_solver",
        {{"cg", FluidLinearSolver::conjugate_gradient}, {"cholesky", FluidLinearSolver::cholesky}},
        optional_key(),
        "Linear solver of the implicit scheme: Jacobi-preconditioned CG (Cholesky when it "
        "stalls) or sparse Cholesky every step.",
        [](auto& c) -> auto& { return c.fluid.solver.linear_solver; }));
    k.push_back(integer(
        "fluid.flow_interval_steps", units::none, {ge(1.0), {}}, optional_key(),
        "Multi-rate flow: the channel flow and the pressure solve run every this many "
        "mechanical steps, over their summed length (backward Euler is stable for any "
        "step), and earlier when the network changes or a domain saturates by compression; "
        "the storage law (E17/E18) and the fluid forces (E19/E20) follow every step, so the "
        "inventory stays exactly conserved. 1: the flow every step. More than 1 needs "
        "fluid.scheme = \"implicit\" (docs/fluid-coupling.md, \"Multi-rate flow\").",
        [](auto& c) -> auto& { return c.fluid.flow_interval_steps; }));
    k.push_back(choice<FluidBoundaryKind>(
        "fluid.boundary.left",
        {{"no_flow", FluidBoundaryKind::no_flow},
         {"fixed_pressure", FluidBoundaryKind::fixed_pressure}},
        optional_key(), "The left side: sealed or held at left_pressure_mpa.",
        [](auto& c) -> auto& { return c.fluid.boundaries[0].kind; }));
    k.push_back(real(
        "fluid.boundary.left_pressure_mpa", mpa, {ge(0.0), le(1e4)}, optional_key(),
        "Pressure of the left side's reservoir when it is fixed_pressure.",
        [](auto& c) -> auto& { return c.fluid.boundaries[0].pressure; }));
    k.push_back(choice<FluidBoundaryKind>(
        "fluid.boundary.right",
        {{"no_flow", FluidBoundaryKind::no_flow},
         {"fixed_pressure", FluidBoundaryKind::fixed_pressure}},
        optional_key(), "The right side: sealed or held at right_pressure_mpa.",
        [](auto& c) -> auto& { return c.fluid.boundaries[1].kind; }));
    k.push_back(real(
        "fluid.boundary.right_pressure_mpa", mpa, {ge(0.0), le(1e4)}, optional_key(),
        "Pressure of the right side's reservoir when it is fixed_pressure.",
        [](auto& c) -> auto& { return c.fluid.boundaries[1].pressure; }));
    k.push_back(choice<FluidBoundaryKind>(
        "fluid.boundary.bottom",
        {{"no_flow", FluidBoundaryKind::no_flow},
         {"fixed_pressure", FluidBoundaryKind::fixed_pressure}},
        optional_key(), "The bottom side: sealed or held at bottom_pressure_mpa.",
        [](auto& c) -> auto& { return c.fluid.boundaries[2].kind; }));
    k.push_back(real(
        "fluid.boundary.bottom_pressure_mpa", mpa, {ge(0.0), le(1e4)}, optional_key(),
        "Pressure of the bottom side's reservoir when it is fixed_pressure.",
        [](auto& c) -> auto& { return c.fluid.boundaries[2].pressure; }));
    k.push_back(choice<FluidBoundaryKind>(
        "fluid.boundary.top",
        {{"no_flow", FluidBoundaryKind::no_flow},
         {"fixed_pressure", FluidBoundaryKind::fixed_pressure}},
        optional_key(), "The top side: sealed or held at top_pressure_mpa.",
        [](auto& c) -> auto& { return c.fluid.boundaries[3].kind; }));
    k.push_back(real(
        "fluid.boundary.top_pressure_mpa", mpa, {ge(0.0), le(1e4)}, optional_key(),
        "Pressure of the top side's reservoir when it is fixed_pressure.",
        [](auto& c) -> auto& { return c.fluid.boundaries[3].pressure; }));

    // [confinement]
    k.push_back(real(
        "confinement.stress_x_mpa", mpa, {ge(0.0), le(1e4)}, optional_key(),
        "Target stress of the left and right servo walls (compression positive).",
        [](auto& c) -> auto& { return c.confinement.stress_x; }));
    k.push_back(real(
        "confinement.stress_y_mpa", mpa, {ge(0.0), le(1e4)}, optional_key(),
        "Target stress of the bottom and top servo walls.",
        [](auto& c) -> auto& { return c.confinement.stress_y; }));
    k.push_back(integer(
        "confinement.ramp_steps", units::steps, {ge(0.0), {}}, optional_key(),
        "The servo targets rise linearly from 0 over this many steps (a slow approach "
        "excites little ringing of the specimen).",
        [](auto& c) -> auto& { return c.confinement.ramp_steps; }));
    k.push_back(real(
        "confinement.max_wall_speed_m_s", units::m_per_s, {gt(0.0), le(1e4)}, optional_key(),
        "The servo walls move no faster than this while confining: a wall that closes on the "
        "specimen faster sends a stress wave of about rho c v into it (2.6 MPa at 0.2 m/s in "
        "granite) and can break the edge bonds.",
        [](auto& c) -> auto& { return c.confinement.max_wall_speed; }));
    k.push_back(real(
        "confinement.kinetic_fraction", none, {gt(0.0), lt(1.0)}, optional_key(),
        "Equilibrium: the kinetic energy below this fraction of the work the walls did on the "
        "specimen (sum of F dx / 2)...",
        [](auto& c) -> auto& { return c.confinement.kinetic_fraction; }));
    k.push_back(real(
        "confinement.tolerance", none, {gt(0.0), lt(1.0)}, optional_key(),
        "... and every wall stress within this fraction of its target...",
        [](auto& c) -> auto& { return c.confinement.tolerance; }));
    k.push_back(integer(
        "confinement.check_steps", units::steps, {ge(1.0), {}}, optional_key(),
        "... checked every this many steps ...",
        [](auto& c) -> auto& { return c.confinement.check_steps; }));
    k.push_back(integer(
        "confinement.checks_in_a_row", none, {ge(1.0), {}}, optional_key(),
        "... at this many checks in a row.",
        [](auto& c) -> auto& { return c.confinement.checks_in_a_row; }));
    k.push_back(integer(
        "confinement.max_steps", units::steps, {ge(1.0), {}}, optional_key(),
        "The run stops with an error when equilibrium is not reached within this many steps.",
        [](auto& c) -> auto& { return c.confinement.max_steps; }));

    // [permeability]
    k.push_back(real(
        "permeability.steady_tolerance", none, {gt(0.0), le(0.1)}, optional_key(),
        "Steady state: |Q_in - Q_out| and the change of Q_in over a fluid step are both below "
        "this fraction of Q_in.",
        [](auto& c) -> auto& { return c.permeability.steady_tolerance; }));
    k.push_back(real(
        "permeability.fluid_step_growth", none, {ge(1.0), le(10.0)}, optional_key(),
        "The fluid-only steps toward steady state start at the mechanical step and grow by "
        "this factor (the implicit scheme is stable for any step).",
        [](auto& c) -> auto& { return c.permeability.fluid_step_growth; }));
    k.push_back(integer(
        "permeability.max_fluid_steps", units::steps, {ge(1.0), {}}, optional_key(),
        "The test stops with an error when the flow is not steady after this many fluid "
        "steps.",
        [](auto& c) -> auto& { return c.permeability.max_fluid_steps; }));
    k.push_back(integer(
        "permeability.settle_max_steps", units::steps, {ge(0.0), {}}, optional_key(),
        "At most this many coupled steps (fluid forces on) between the two steady solves, in "
        "which the skeleton settles under the seepage forces; 0 keeps it as consolidated.",
        [](auto& c) -> auto& { return c.permeability.settle_max_steps; }));
    k.push_back(real(
        "permeability.settle_kinetic_fraction", none, {gt(0.0), lt(1.0)}, optional_key(),
        "The skeleton has settled once its kinetic energy is below this fraction of its peak "
        "in the coupled phase (checked every 1000 steps).",
        [](auto& c) -> auto& { return c.permeability.settle_kinetic_fraction; }));

    // [injection]
    k.push_back(real(
        "injection.pressurizing_rate_mpa_s", units::mpa_per_s, {gt(0.0), le(1e8)}, optional_key(),
        "R: the borehole is pumped at Q_in = R V_b / K_f (V_b its apparent volume at the start "
        "of injection), the rate at which a sealed, rigid borehole's pressure would rise by "
        "R. The default (1 MPa per ms) is quasi-static for the mechanics: 30 MPa take 30 ms, "
        "hundreds of P-wave transits of a 200 mm specimen (spec section 13).",
        [](auto& c) -> auto& { return c.injection.pressurizing_rate; }));
    // The stop criteria and the report's confirmation threshold: outside the fingerprint.
    const std::size_t first_run_end_key = k.size();
    k.push_back(choice<bool>(
        "injection.stop_at_fluid_boundary", {{"true", true}, {"false", false}}, optional_key(),
        "Stop once the fluid has reached the specimen's outline (the borehole's saturated "
        "cluster has a channel to a side: the source's measurement point, spec section 10) "
        "and the margin injection.fluid_boundary_margin has passed (a TOML boolean).",
        [](auto& c) -> auto& { return c.injection.stop_at_fluid_boundary; }));
    k.push_back(real(
        "injection.fluid_boundary_margin", none, {ge(0.0), le(100.0)}, optional_key(),
        "With stop_at_fluid_boundary: the run goes on after the fluid reached the outline for "
        "this fraction of the injection time that took, so that the pressure's fall after "
        "breakdown is recorded.",
        [](auto& c) -> auto& { return c.injection.fluid_boundary_margin; }));
    k.push_back(real(
        "injection.stop_pressure_fraction", none, {ge(0.0), lt(1.0)}, optional_key(),
        "Stop once the borehole pressure, after its peak, has fallen below this fraction of "
        "the peak (checked every output interval); 0: off.",
        [](auto& c) -> auto& { return c.injection.stop_pressure_fraction; }));
    k.push_back(real(
        "injection.max_time_s", units::s, {ge(0.0), le(1e6)}, optional_key(),
        "Stop after this much simulated time since the start of injection; 0: no limit.",
        [](auto& c) -> auto& { return c.injection.max_time; }));
    k.push_back(choice<bool>(
        "injection.stop_at_edge", {{"true", true}, {"false", false}}, optional_key(),
        "Stop when a crack lies within one r_max of the specimen's outline (a TOML boolean).",
        [](auto& c) -> auto& { return c.injection.stop_at_edge; }));
    k.push_back(real(
        "injection.breakdown_confirmation_drop", none, {gt(0.0), lt(1.0)}, optional_key(),
        "The report's breakdown_confirmed: true once the borehole pressure has fallen below "
        "(1 - this) x its peak after the peak; otherwise the peak is a censored maximum.",
        [](auto& c) -> auto& { return c.injection.breakdown_confirmation_drop; }));
    for (std::size_t i = first_run_end_key; i < k.size(); ++i)
        k[i].fingerprinted = false;

    // [checkpoint]
    k.push_back(real(
        "checkpoint.interval_wall_s", units::s, {ge(0.0), le(1e7)}, optional_key(),
        "A checkpoint is written once this much wall-clock time has passed since the last "
        "one (checked after each output interval, and after each fluid step of the "
        "permeability test's fluid-only phases); 0 switches it off.",
        [](auto& c) -> auto& { return c.checkpoint.interval_wall_s; }));
    k.push_back(integer(
        "checkpoint.interval_steps", units::steps, {ge(0.0), {}}, optional_key(),
        "A checkpoint is written once this many steps have passed since the last one "
        "(checked after each output interval, so it rounds up to a multiple of "
        "output.interval_steps; the permeability test's fluid-only steps do not count); 0 "
        "switches it off.",
        [](auto& c) -> auto& { return c.checkpoint.interval_steps; }));

    s.rules = make_rules();
    return s;
}

std::string markdown_cell(const std::string& text) {
    std::string out;
    for (const char c : text)
        out += c == '|' ? std::string("\\|") : std::string(1, c);
    return out;
}

} // namespace

const CaseSchema& case_schema() {
    static const CaseSchema schema = make_schema();
    return schema;
}

std::string case_schema_markdown() {
    const auto& schema = case_schema();
    std::ostringstream md;
    md << schema_doc_begin_marker << "\n";
    for (const auto& table : schema.tables) {
        md << "\n### " << (table.name.empty() ? table.title : "`" + table.title + "`") << "\n\n"
           << table.doc << "\n\n"
           << "| key | type | unit | default | allowed values | meaning |\n"
           << "|---|---|---|---|---|---|\n";
        for (const auto& key : schema.keys) {
            if (key.table() != table.name)
                continue;
            std::string type, allowed;
            switch (key.kind) {
            case ValueKind::real:
                type = "number";
                allowed = describe_range(key);
                allowed = allowed.empty() ? "any finite number" : "`" + allowed + "`";
                break;
            case ValueKind::integer:
                type = "integer";
                allowed = describe_range(key);
                allowed = allowed.empty() ? "any integer" : "`" + allowed + "`";
                break;
            case ValueKind::text:
                type = "string";
                allowed = "any string";
                break;
            case ValueKind::choice:
                type = "string";
                for (std::size_t i = 0; i < key.choices.size(); ++i)
                    allowed += (i == 0 ? "`\"" : ", `\"") + key.choices[i] + "\"`";
                break;
            }
            const std::string unit =
                key.unit.symbol.empty() ? std::string("-") : std::string(key.unit.symbol);
            std::string default_text = describe_default(key);
            if (key.presence.kind == Presence::Kind::when)
                default_text = "required when `" + key.presence.key + " = \"" + key.presence.value +
                               "\"`, not allowed otherwise";
            else if (key.presence.kind == Presence::Kind::required)
                default_text = "**required**";
            else if (key.presence.default_note.empty())
                default_text = "`" + default_text + "`";
            md << "| `" << key.name() << "` | " << type << " | " << markdown_cell(unit) << " | "
               << markdown_cell(default_text) << " | " << markdown_cell(allowed) << " | "
               << markdown_cell(key.doc) << " |\n";
        }
    }
    md << "\n### Consistency rules\n\n"
       << "Checked once every key a rule reads holds a valid value:\n\n";
    for (const auto& rule : schema.rules)
        md << "- " << rule.doc << "\n";
    md << "\n" << schema_doc_end_marker << "\n";
    return md.str();
}

} // namespace hfdem
