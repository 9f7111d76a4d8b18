#include "scenarios/case_sweep.hpp"

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/case_values.hpp"

#include <cctype>
#include <fmt/format.h>

namespace hfdem {

namespace {

std::string trimmed(const std::string& text) {
    const auto first = text.find_first_not_of(" \t");
    const auto last = text.find_last_not_of(" \t");
    return first == std::string::npos ? std::string{} : text.substr(first, last - first + 1);
}

// "-name=value" of one override: the key's last part, and the value with the
// characters a file name should not hold dropped (quotes, slashes, spaces).
std::string name_part(const CaseOverride& o) {
    const auto dot = o.key.rfind('.');
    std::string part = "-" + (dot == std::string::npos ? o.key : o.key.substr(dot + 1)) + "=";
    for (char c : o.value)
        if (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+' ||
            c == '_')
            part += c;
    return part;
}

} // namespace

SweepCase sweep_case(const std::string& base, std::vector<CaseOverride> overrides) {
    SweepCase c{base, std::move(overrides)};
    for (const CaseOverride& o : c.overrides)
        c.name += name_part(o);
    return c;
}

SweepFactor parse_sweep_factor(const std::string& text) {
    const auto fail = [&](const std::string& why) {
        throw InputError(
            {InputIssue{"--vary", 0, text, why + ", e.g. fluid.viscosity_pa_s=1e-4,0.1"}});
    };
    const auto eq = text.find('=');
    if (eq == std::string::npos || trimmed(text.substr(0, eq)).empty())
        fail("expected KEY=VALUE,VALUE,...");
    SweepFactor f{trimmed(text.substr(0, eq)), {}};
    std::string rest = text.substr(eq + 1);
    for (std::size_t start = 0;;) {
        const auto comma = rest.find(',', start);
        const std::string value = trimmed(rest.substr(start, comma - start));
        if (!value.empty())
            f.values.push_back(value);
        if (comma == std::string::npos)
            break;
        start = comma + 1;
    }
    if (f.values.empty())
        fail("expected at least one value");
    return f;
}

std::vector<SweepCase> sweep_cases(const std::string& base_name,
                                   const std::vector<SweepFactor>& factors, SweepDesign design) {
    std::vector<SweepCase> cases;
    if (design == SweepDesign::one_at_a_time) {
        cases.push_back(sweep_case(base_name, {}));
        for (const SweepFactor& f : factors)
            for (const std::string& v : f.values)
                cases.push_back(sweep_case(base_name, {{f.key, v}}));
        return cases;
    }
    // The factorial, the last factor varying fastest.
    std::vector<std::size_t> index(factors.size(), 0);
    for (;;) {
        std::vector<CaseOverride> overrides;
        for (std::size_t k = 0; k < factors.size(); ++k)
            overrides.push_back({factors[k].key, factors[k].values[index[k]]});
        cases.push_back(sweep_case(base_name, std::move(overrides)));
        std::size_t k = factors.size();
        while (k > 0 && ++index[k - 1] == factors[k - 1].values.size())
            index[--k] = 0;
        if (k == 0)
            break;
    }
    return cases;
}

std::vector<BatchCase> write_sweep_cases(const std::filesystem::path& base_file,
                                         const std::vector<SweepCase>& cases,
                                         const std::filesystem::path& cases_dir) {
    std::vector<std::pair<std::string, std::string>> texts;
    for (const SweepCase& c : cases) {
        const CaseConfig config = load_case_file(base_file.string(), c.overrides);
        std::string header = fmt::format("# Case {} of a sweep of {} (hfdem sweep):\n", c.name,
                                         base_file.filename().string());
        for (const CaseOverride& o : c.overrides)
            header += fmt::format("#   {} = {}\n", o.key, o.value);
        header += "# The resolved case: every key, defaults included.\n";
        texts.emplace_back(c.name, resolved_case_toml(config, header));
    }
    std::filesystem::create_directories(cases_dir);
    std::vector<BatchCase> batch;
    for (const auto& [name, text] : texts) {
        const std::filesystem::path file = cases_dir / (name + ".toml");
        write_file_atomically(file, text);
        batch.push_back({name, file});
    }
    return batch;
}

} // namespace hfdem
