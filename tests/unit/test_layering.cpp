// The layering (CONTRIBUTING.md, ARCHITECTURE.md): dependencies point one way. io is used
// by scenarios and apps only, so src/io includes no scenarios/ header, and the physics
// folders include neither io/ nor scenarios/ headers. Every .hpp, .cpp and .hpp.in under
// src is read; each #include of a header in a folder its own folder must not reach is a
// failure naming the file, the line and the rule. (No exceptions today; one would be
// listed here with its reason.)

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <iterator>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

const fs::path src_dir = fs::path(HFDEM_SOURCE_DIR) / "src";

const std::set<std::string> physics = {"core",     "model",   "mechanics",  "fluid",
                                       "fracture", "packing", "simulation", "analysis"};

// The folders under src whose headers each folder must not include, and why.
struct Rule {
    std::set<std::string> forbidden;
    std::string why;
};
std::map<std::string, Rule> rules() {
    std::map<std::string, Rule> r;
    r["io"] = {{"scenarios"},
               "io must not include scenarios/ headers (io is used by scenarios "
               "and apps, never the other way)"};
    for (const std::string& folder : physics)
        r[folder] = {{"io", "scenarios"},
                     "a physics folder (" + folder +
                         ") must include neither io/ nor scenarios/ headers"};
    return r;
}

bool is_source(const fs::path& path) {
    const std::string name = path.filename().string();
    const auto ends_with = [&name](const std::string& tail) {
        return name.size() >= tail.size() &&
               name.compare(name.size() - tail.size(), tail.size(), tail) == 0;
    };
    return ends_with(".hpp") || ends_with(".cpp") || ends_with(".hpp.in");
}

// The folder under src that `included` (as written in `file`'s #include) lies in, if any:
// the first component of a path written from src ("io/checkpoint.hpp"), or where a
// relative one ("../io/checkpoint.hpp") leads from the file's folder.
std::optional<std::string> included_folder(const fs::path& file, const std::string& included) {
    fs::path path(included);
    if (included.starts_with("./") || included.starts_with("../"))
        path = fs::relative((file.parent_path() / path).lexically_normal(), src_dir);
    auto first = path.begin();
    if (first == path.end() || std::next(first) == path.end())
        return std::nullopt; // a file with no folder: the including file's own folder
    return first->string();
}

struct Violation {
    fs::path file;
    int line = 0;
    std::string text;
    std::string rule;
};

std::vector<Violation> violations(std::size_t& files_read) {
    static const std::regex include_line(R"(^\s*#\s*include\s*["<]([^">]+)[">])");
    const std::map<std::string, Rule> ruled = rules();
    std::vector<Violation> found;
    files_read = 0;
    for (const fs::directory_entry& entry : fs::recursive_directory_iterator(src_dir)) {
        if (!entry.is_regular_file() || !is_source(entry.path()))
            continue;
        const fs::path relative = fs::relative(entry.path(), src_dir);
        const auto rule = ruled.find(relative.begin()->string());
        ++files_read;
        if (rule == ruled.end())
            continue;
        std::ifstream in(entry.path());
        std::string text;
        for (int line = 1; std::getline(in, text); ++line) {
            std::smatch match;
            if (!std::regex_search(text, match, include_line))
                continue;
            const auto folder = included_folder(entry.path(), match[1].str());
            if (folder && rule->second.forbidden.contains(*folder))
                found.push_back({relative, line, text, rule->second.why});
        }
    }
    return found;
}

} // namespace

TEST(Layering, EveryFolderUnderSrcHasItsPlace) {
    // A new folder must be placed in the layering (physics, io or scenarios) here, so
    // that the rules below cannot silently miss it.
    std::set<std::string> known = physics;
    known.insert({"io", "scenarios"});
    std::set<std::string> present;
    for (const fs::directory_entry& entry : fs::directory_iterator(src_dir))
        if (entry.is_directory())
            present.insert(entry.path().filename().string());
    for (const std::string& folder : present)
        EXPECT_TRUE(known.contains(folder))
            << "src/" << folder << " is in no layer: add it to tests/unit/test_layering.cpp";
    for (const std::string& folder : known)
        EXPECT_TRUE(present.contains(folder))
            << "src/" << folder << " is gone: update tests/unit/test_layering.cpp";
}

TEST(Layering, IoIncludesNoScenarioAndPhysicsIncludesNeitherIoNorScenarios) {
    std::size_t files_read = 0;
    const std::vector<Violation> found = violations(files_read);
    EXPECT_GT(files_read, 100u) << "read too few files under " << src_dir;
    for (const Violation& v : found)
        ADD_FAILURE() << "src/" << v.file.generic_string() << ":" << v.line << ": " << v.text
                      << "\n  " << v.rule;
}
