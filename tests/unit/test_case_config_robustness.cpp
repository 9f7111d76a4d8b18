// Files that are not case files are refused with an InputError, quickly and without a
// crash: malformed TOML, binary files, empty files, huge files, endless devices, text
// in other encodings, and the inputs the fuzzer (tests/fuzz) found to reach undefined
// behaviour in toml++ 3.3.

#include "core/error.hpp"
#include "io/case_config.hpp"
#include "io/case_text_screen.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

using namespace hfdem;
namespace fs = std::filesystem;

namespace {

// Lines: 1 scenario, 2 [specimen], 3 outline, 4 width_mm, 5 height_mm, 6 radius_min_mm,
// 7 radius_max_mm; anything appended starts at line 8.
const std::string tiny_ucs = R"(scenario = "ucs"
[specimen]
outline = "rectangle"
width_mm = 12
height_mm = 24
radius_min_mm = 0.5
radius_max_mm = 1.0
)";

std::vector<InputIssue> issues_of(const std::string& text) {
    try {
        parse_case_text(text, "case.toml");
    } catch (const InputError& error) {
        return error.issues();
    }
    return {};
}

std::vector<InputIssue> file_issues(const fs::path& path) {
    try {
        load_case_file(path.string());
    } catch (const InputError& error) {
        return error.issues();
    }
    return {};
}

// A scratch directory of this test process.
fs::path scratch() {
    const fs::path dir =
        fs::temp_directory_path() / ("hfdem-robustness-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    return dir;
}

fs::path write_file(const std::string& name, const std::string& bytes) {
    const fs::path path = scratch() / name;
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
}

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

// The only issue of a refused text, its message checked for `part`.
void expect_refused(const std::string& text, int line, const std::string& part) {
    const auto issues = issues_of(text);
    ASSERT_EQ(issues.size(), 1u) << text;
    EXPECT_EQ(issues[0].line, line) << issues[0].message;
    EXPECT_TRUE(contains(issues[0].message, part)) << issues[0].message;
}

} // namespace

TEST(CaseFileRobustness, MalformedTomlIsRefusedWithTheLine) {
    expect_refused(tiny_ucs + "[rock\n", 8, "TOML syntax error at line 8");
    expect_refused(tiny_ucs + "friction = = 0.5\n", 8, "TOML syntax error at line 8");
    expect_refused(tiny_ucs + "title = \"\"\"never closed\n", 8, "TOML syntax error");
}

TEST(CaseFileRobustness, EmptyFilesAreRefusedForTheirMissingKeys) {
    for (const std::string text : {"", "\n\n", "   \t\n", "\xef\xbb\xbf", "# only a comment\n"}) {
        const auto issues = file_issues(write_file("empty.toml", text));
        ASSERT_FALSE(issues.empty()) << "'" << text << "'";
        EXPECT_EQ(issues[0].key, "scenario");
        EXPECT_TRUE(contains(issues[0].message, "missing required key")) << issues[0].message;
    }
}

TEST(CaseFileRobustness, BinaryFilesAreRefused) {
    // Seeded random bytes: a NUL comes within the first few hundred.
    std::mt19937 random(2024);
    std::string bytes(65536, '\0');
    for (char& c : bytes)
        c = static_cast<char>(random() & 0xFF);
    const auto issues = file_issues(write_file("random.bin", bytes));
    ASSERT_EQ(issues.size(), 1u);
    EXPECT_TRUE(contains(issues[0].message, "not a text file")) << issues[0].message;
    EXPECT_TRUE(contains(issues[0].message, "is a NUL byte")) << issues[0].message;

    // The head of an ELF executable, and high bytes without a NUL (not UTF-8).
    expect_refused(std::string("\x7f"
                               "ELF\x02\x01\x01\x00\x00",
                               9),
                   1, "byte 7 is a NUL byte");
    std::string high;
    for (int k = 0; k < 256; ++k)
        high += static_cast<char>(0x80 + (k * 37) % 128);
    expect_refused(high, 1, "invalid UTF-8 (byte 0x80)");
}

TEST(CaseFileRobustness, OtherEncodingsAreRefused) {
    // "scenario" in UTF-16 LE with its byte-order mark.
    expect_refused(std::string("\xff\xfes\0c\0", 6), 1, "UTF-16");
    expect_refused(std::string("\xfe\xff\0s\0c", 6), 1, "save it as UTF-8");
    // Latin-1 'é' (a lone 0xE9) in a title.
    expect_refused(tiny_ucs + "title = \"caf\xe9\"\n", 8, "invalid UTF-8 (byte 0xE9)");
    // An overlong '/' and a UTF-8-encoded surrogate.
    expect_refused(tiny_ucs + "title = \"\xc0\xaf\"\n", 8, "invalid UTF-8");
    expect_refused(tiny_ucs + "title = \"\xed\xa0\x80\"\n", 8, "invalid UTF-8");
}

TEST(CaseFileRobustness, HugeFilesAreRefusedBeforeReading) {
    // 50 MiB of comment lines: refused from its size, not read.
    const fs::path path = scratch() / "huge.toml";
    {
        std::ofstream out(path, std::ios::binary);
        const std::string block = std::string(1023, '#') + "\n";
        std::string chunk;
        for (int k = 0; k < 1024; ++k)
            chunk += block; // 1 MiB
        for (int k = 0; k < 50; ++k)
            out << chunk;
    }
    ASSERT_EQ(fs::file_size(path), 50u << 20);
    const auto issues = file_issues(path);
    fs::remove(path);
    ASSERT_EQ(issues.size(), 1u);
    EXPECT_EQ(issues[0].file, path.string());
    EXPECT_TRUE(contains(issues[0].message, "the case file is 50 MiB, over the limit of 4 MiB"))
        << issues[0].message;
    EXPECT_TRUE(contains(issues[0].message, "max_case_file_bytes")) << issues[0].message;
}

TEST(CaseFileRobustness, TextOverTheLimitIsRefusedAndTheLimitItselfIsNot) {
    const std::string over(max_case_file_bytes + 1, '\n');
    expect_refused(over, 0, "over the limit of 4 MiB");
    // Exactly at the limit: parsed (blank lines, then the case).
    std::string at_limit(max_case_file_bytes - tiny_ucs.size(), '\n');
    at_limit += tiny_ucs;
    ASSERT_EQ(at_limit.size(), max_case_file_bytes);
    EXPECT_TRUE(issues_of(at_limit).empty());
}

TEST(CaseFileRobustness, AnEndlessDeviceIsReadOnlyUpToTheLimit) {
    if (!fs::exists("/dev/zero"))
        GTEST_SKIP() << "no /dev/zero";
    const auto issues = file_issues("/dev/zero");
    ASSERT_EQ(issues.size(), 1u);
    EXPECT_TRUE(contains(issues[0].message, "more than 4 MiB")) << issues[0].message;
}

TEST(CaseFileRobustness, DeepNestingIsRefusedWithoutExhaustingTheStack) {
    expect_refused("a = " + std::string(100000, '['), 1, "TOML syntax error");
    std::string inline_tables = "a = ";
    for (int k = 0; k < 20000; ++k)
        inline_tables += "{b = ";
    expect_refused(inline_tables, 1, "TOML syntax error");
}

TEST(CaseFileRobustness, AMegabyteKeyIsRefusedQuicklyAndShownShort) {
    const std::string key(1 << 20, 'k');
    const auto issues = issues_of(tiny_ucs + key + " = 1\n");
    ASSERT_EQ(issues.size(), 1u);
    EXPECT_EQ(issues[0].line, 8);
    EXPECT_LT(issues[0].key.size(), 110u);
    EXPECT_LT(issues[0].message.size(), 1000u) << issues[0].message.substr(0, 200);
    EXPECT_TRUE(contains(issues[0].message, "unknown key 'kkkk")) << issues[0].message;
}

// Text other than ASCII may be in strings and comments, nowhere else (TOML 1.0).
TEST(CaseFileRobustness, OtherThanAsciiOnlyInStringsAndComments) {
    EXPECT_TRUE(issues_of("title = \"Gr\xc3\xa8s, \xcf\x83_c = 15 MPa\" # caf\xc3\xa9\n" + tiny_ucs)
                    .empty());
    EXPECT_TRUE(issues_of("title = '''\n\xc2\xa7 \xef\xbb\x9f\n'''\n" + tiny_ucs).empty());
    // "12 µm": a unit after the number.
    std::string with_unit = tiny_ucs;
    with_unit.replace(with_unit.find("width_mm = 12\n"), 14, "width_mm = 12 \xc2\xb5m\n");
    expect_refused(with_unit, 4, "column 15: '\xc2\xb5' (U+00B5) outside a string or a comment");
}

// toml++ 3.3.0 reaches __builtin_unreachable() when it asks whether some characters are
// whitespace (marzer/tomlplusplus#190, #295): found by tests/fuzz. Each is refused
// before the parser sees it.
TEST(CaseFileRobustness, TextThatToml33MisreadsIsRefused) {
    expect_refused("\xef\xbb\x9f", 1, "(U+FEDF) outside a string or a comment");
    expect_refused(tiny_ucs + "[rock.\"\xc3\xa9\"]\n", 8, "in a quoted key");
    expect_refused(tiny_ucs + "\"caf\xc3\xa9\" = 1\n", 8, "in a quoted key");
    expect_refused(tiny_ucs + "x = { a = 1, \"\xc3\xa9\" = 2 }\n", 8, "in a quoted key");
    // A date with a quote in it is a bare value: the quote opens no string.
    expect_refused(tiny_ucs + "d = 1979-05-27Z'\xef\xbb\xbd'\n", 8, "outside a string");
    // After a line-ending backslash (#190), and after a backslash at all.
    expect_refused(tiny_ucs + "title = \"\"\"\\\n\xc2\xa7\"\"\"\n", 9,
                   "write it as the escape \\u00A7");
    expect_refused(tiny_ucs + "title = \"\"\"a \\   \n\n   \xc2\xa7\"\"\"\n", 10, "\\u00A7");
    expect_refused(tiny_ucs + "title = \"\"\"\\\xc3\xa9\"\"\"\n", 8, "after a backslash");
    // Other characters after a line-ending backslash are fine.
    EXPECT_TRUE(issues_of("title = \"\"\"\\\n  \xe4\xb8\x80\"\"\"\n" + tiny_ucs).empty());
    // inf, nan and the most negative integer inside arrays: toml++'s formatter is
    // undefined for them, the loader writes its messages itself.
    const auto issues =
        issues_of(tiny_ucs + "[[rock]]\nfriction = -inf\n[[rock]]\nfriction = nan\n");
    ASSERT_FALSE(issues.empty());
    EXPECT_TRUE(contains(issues[0].message, "-inf")) << issues[0].message;
    const auto extremes = issues_of(tiny_ucs + "[rock]\nfriction = [-9223372036854775808, inf]\n");
    ASSERT_EQ(extremes.size(), 1u);
    EXPECT_TRUE(contains(extremes[0].message, "got an array [-9223372036854775808, inf]"))
        << extremes[0].message;
}

TEST(CaseFileRobustness, TheWhitespaceLookupRangesOfToml33) {
    // Blocks of 0x3FA code points from U+00A0; blocks 0, 11 and 63 fall through.
    for (const char32_t c :
         {0x41u, 0xA0u, 0x49Au, 0x2C5Du, 0x3000u, 0x3058u, 0xFB25u, 0xFEFFu, 0x1F600u})
        EXPECT_FALSE(toml_whitespace_lookup_undefined(c)) << std::hex << unsigned(c);
    for (const char32_t c : {0xA1u, 0xE9u, 0x3C3u, 0x499u, 0x2C5Eu, 0x2FFFu, 0x3001u, 0x3057u,
                             0xFB26u, 0xFEDFu, 0xFEFEu})
        EXPECT_TRUE(toml_whitespace_lookup_undefined(c)) << std::hex << unsigned(c);
}
