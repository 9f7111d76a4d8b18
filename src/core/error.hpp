#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace hfdem {

// One problem found in a case file: where it is and what was expected.
struct InputIssue {
    std::string file;
    int line = 0; // 0 when the key is missing (no line to point at)
    std::string key;
    std::string message;
};

// Thrown when a case file is invalid. Carries every issue of the file at once.
class InputError : public std::runtime_error {
  public:
    explicit InputError(std::vector<InputIssue> issues);
    const std::vector<InputIssue>& issues() const { return issues_; }

  private:
    std::vector<InputIssue> issues_;
};

// Thrown when a run cannot go on (unstable numerics, impossible geometry...).
class SimulationError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

std::string format_issues(const std::vector<InputIssue>& issues);

} // namespace hfdem
