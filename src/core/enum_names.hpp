#pragma once

// The spelling a table of (name, value) pairs (the case files' names of an enum, e.g.
// dashpot_scheme_names) gives one value, for messages and summaries.

namespace hfdem {

template <class Names, class Enum> const char* name_of(const Names& names, Enum value) {
    for (const auto& [name, known] : names)
        if (known == value)
            return name;
    return "unknown";
}

} // namespace hfdem
