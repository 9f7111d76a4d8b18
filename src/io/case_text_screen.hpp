#pragma once

// Text-level checks of a case file, before the TOML parser sees it.

#include <optional>
#include <string>
#include <string_view>

namespace hfdem {

// Why a text is refused, and where (line 1-based; 0 when it is the whole file).
struct TextProblem {
    int line = 0;
    std::string message;
};

// Refuses what is not UTF-8 TOML text, or what the TOML library cannot read safely:
//   - UTF-16/32 text (its byte-order mark) and NUL bytes (binary files);
//   - invalid UTF-8;
//   - characters other than ASCII outside strings and comments (never valid TOML);
//   - the characters on which toml++ 3.3.0 (Debian 12's) reaches undefined behaviour
//     (toml_whitespace_lookup_undefined) where it classifies them as whitespace or
//     not: in quoted keys and after a backslash in a multi-line basic string
//     (marzer/tomlplusplus#190 and #295; fixed upstream by #305).
// Strings that are values and comments may hold any character: a title in Greek or
// with accents is fine. Returns the first problem, or nothing.
std::optional<TextProblem> screen_case_text(std::string_view text);

// The code points for which toml++ 3.3.0's is_non_ascii_horizontal_whitespace reaches
// TOML_UNREACHABLE: U+00A1-U+0499, U+2C5E-U+3057 except U+3000, U+FB26-U+FEFE (the
// blocks of its lookup table that no case handles).
bool toml_whitespace_lookup_undefined(char32_t c);

} // namespace hfdem
