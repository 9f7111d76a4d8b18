#pragma once

// A word as a POSIX shell takes it back unchanged, for the commands the program prints
// or writes (a resume hint, a job script): single quotes, each ' inside as '\''.

#include <string>

namespace hfdem {

inline std::string shell_quoted(const std::string& word) {
    std::string quoted = "'";
    for (char c : word)
        quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return quoted + "'";
}

} // namespace hfdem
