#pragma once

// Whole files as strings, for the tests that write case files and compare outputs.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace hfdem::test {

// The file's bytes (empty when it cannot be opened).
inline std::string read(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

// Writes `text` to `path`, making its folder first.
inline void write(const std::filesystem::path& path, const std::string& text) {
    if (!path.parent_path().empty())
        std::filesystem::create_directories(path.parent_path());
    std::ofstream(path, std::ios::binary) << text;
}

} // namespace hfdem::test
