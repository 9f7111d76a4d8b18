#pragma once

// A fresh, empty directory for one test: TMP/hfdem-SUITE-NAME-PID, emptied first (the
// process id keeps parallel test processes apart).

#include <filesystem>
#include <string>
#include <unistd.h>

namespace hfdem::test {

inline std::filesystem::path scratch_directory(const std::string& suite, const std::string& name) {
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() /
        ("hfdem-" + suite + "-" + name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

} // namespace hfdem::test
