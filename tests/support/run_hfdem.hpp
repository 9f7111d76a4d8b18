#pragma once

#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace hfdem::test {

// What the hfdem program did when a test ran it: exit code and stdout + stderr.
struct Outcome {
    int exit_code;
    std::string output;
};

// Runs the built program (HFDEM_BINARY) with `arguments`, as a user's shell would.
inline Outcome run_hfdem(const std::string& arguments) {
    const std::string command = std::string(HFDEM_BINARY) + " " + arguments + " 2>&1";
    FILE* pipe = popen(command.c_str(), "r");
    std::string output;
    char buffer[4096];
    while (std::fgets(buffer, sizeof buffer, pipe))
        output += buffer;
    const int status = pclose(pipe);
    return {WEXITSTATUS(status), output};
}

} // namespace hfdem::test
