#pragma once

// A small, strict reader of the VTK XML files hfdem writes (.vtp PolyData with ascii
// DataArrays or with raw appended data, zlib-compressed or not; .pvd collections), for
// tests that read back what a run wrote. No XML library is available, so this holds a
// minimal well-formedness-checking XML parser (elements, attributes, character data,
// entities, comments, CDATA; no DTDs) and, on top of it, the checks a VTK reader makes:
// counts, array sizes, cell connectivity, the compressed blocks' headers. It is
// independent of io/vtk_writer on purpose: it checks the files, not the code (the
// validation tier's tests/vtk reads them with VTK's own readers too).
//
// Every error throws VtkReadError naming the file (read_*), the line and what is wrong.
// Non-finite numbers are errors too: hfdem never writes them.

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>
#include <zlib.h>

namespace hfdem::test {

struct VtkReadError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// ---------------------------------------------------------------------------------
// XML

struct XmlElement {
    std::string name;
    std::vector<std::pair<std::string, std::string>> attributes; // values unescaped
    std::vector<XmlElement> children;
    std::string text; // the character data directly inside, entities resolved
    std::size_t line = 0;

    const std::string* find_attribute(std::string_view key) const {
        for (const auto& [k, v] : attributes)
            if (k == key)
                return &v;
        return nullptr;
    }
    const std::string& attribute(std::string_view key) const {
        if (const std::string* v = find_attribute(key))
            return *v;
        throw VtkReadError("line " + std::to_string(line) + ": <" + name +
                           "> lacks the attribute " + std::string(key));
    }
    std::vector<const XmlElement*> children_named(std::string_view child) const {
        std::vector<const XmlElement*> out;
        for (const XmlElement& c : children)
            if (c.name == child)
                out.push_back(&c);
        return out;
    }
};

namespace vtk_reader_detail {

class XmlParser {
  public:
    explicit XmlParser(std::string_view text) : text_(text) {}

    XmlElement parse() {
        if (text_.substr(0, 3) == "\xEF\xBB\xBF")
            pos_ = 3; // UTF-8 byte order mark
        if (text_.substr(pos_, 5) == "<?xml") {
            const std::size_t end = text_.find("?>", pos_);
            if (end == std::string_view::npos)
                fail("unterminated XML declaration");
            pos_ = end + 2;
        }
        skip_misc();
        if (pos_ >= text_.size() || text_[pos_] != '<')
            fail("expected the root element");
        XmlElement root = parse_document_element();
        skip_misc();
        if (pos_ != text_.size())
            fail("content after the root element </" + root.name + ">");
        return root;
    }

  private:
    std::string_view text_;
    std::size_t pos_ = 0;

    std::size_t line_at(std::size_t pos) const {
        return 1 +
               static_cast<std::size_t>(std::count(
                   text_.begin(),
                   text_.begin() + static_cast<std::ptrdiff_t>(std::min(pos, text_.size())), '\n'));
    }
    [[noreturn]] void fail(const std::string& what) const {
        throw VtkReadError("line " + std::to_string(line_at(pos_)) + ": malformed XML: " + what);
    }

    static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
    static bool is_name_start(char c) {
        return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_' || c == ':';
    }
    static bool is_name_char(char c) {
        return is_name_start(c) || (c >= '0' && c <= '9') || c == '-' || c == '.';
    }

    void skip_space() {
        while (pos_ < text_.size() && is_space(text_[pos_]))
            ++pos_;
    }
    bool starts_with(std::string_view s) const { return text_.substr(pos_, s.size()) == s; }

    // Whitespace, comments and processing instructions, outside the root element.
    void skip_misc() {
        for (;;) {
            skip_space();
            if (starts_with("<!--"))
                skip_comment();
            else if (starts_with("<?"))
                skip_processing_instruction();
            else
                return;
        }
    }
    void skip_comment() {
        const std::size_t end = text_.find("--", pos_ + 4);
        if (end == std::string_view::npos)
            fail("unterminated comment");
        if (end + 2 >= text_.size() || text_[end + 2] != '>')
            fail("'--' inside a comment");
        pos_ = end + 3;
    }
    void skip_processing_instruction() {
        const std::size_t end = text_.find("?>", pos_ + 2);
        if (end == std::string_view::npos)
            fail("unterminated processing instruction");
        if (text_.substr(pos_, 5) == "<?xml" &&
            (pos_ + 5 < text_.size() && (is_space(text_[pos_ + 5]) || text_[pos_ + 5] == '?')))
            fail("XML declaration not at the start of the document");
        pos_ = end + 2;
    }

    std::string parse_name() {
        const std::size_t begin = pos_;
        if (pos_ >= text_.size() || !is_name_start(text_[pos_]))
            fail("expected a name");
        while (pos_ < text_.size() && is_name_char(text_[pos_]))
            ++pos_;
        return std::string(text_.substr(begin, pos_ - begin));
    }

    static void append_utf8(std::string& out, std::uint32_t code) {
        if (code < 0x80) {
            out += static_cast<char>(code);
        } else if (code < 0x800) {
            out += static_cast<char>(0xC0 | (code >> 6));
            out += static_cast<char>(0x80 | (code & 0x3F));
        } else if (code < 0x10000) {
            out += static_cast<char>(0xE0 | (code >> 12));
            out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (code & 0x3F));
        } else {
            out += static_cast<char>(0xF0 | (code >> 18));
            out += static_cast<char>(0x80 | ((code >> 12) & 0x3F));
            out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (code & 0x3F));
        }
    }

    // At '&': appends the referenced character and moves past the ';'.
    void parse_reference(std::string& out) {
        const std::size_t end = text_.find(';', pos_);
        if (end == std::string_view::npos || end - pos_ > 12)
            fail("'&' that does not start an entity reference");
        const std::string_view ref = text_.substr(pos_ + 1, end - pos_ - 1);
        if (ref == "amp")
            out += '&';
        else if (ref == "lt")
            out += '<';
        else if (ref == "gt")
            out += '>';
        else if (ref == "quot")
            out += '"';
        else if (ref == "apos")
            out += '\'';
        else if (ref.size() >= 2 && ref[0] == '#') {
            const bool hex = ref[1] == 'x';
            const std::string_view digits = ref.substr(hex ? 2 : 1);
            std::uint32_t code = 0;
            const auto [p, ec] =
                std::from_chars(digits.data(), digits.data() + digits.size(), code, hex ? 16 : 10);
            if (digits.empty() || ec != std::errc() || p != digits.data() + digits.size())
                fail("bad character reference &" + std::string(ref) + ";");
            const bool allowed =
                code == 0x9 || code == 0xA || code == 0xD || (code >= 0x20 && code <= 0xD7FF) ||
                (code >= 0xE000 && code <= 0xFFFD) || (code >= 0x10000 && code <= 0x10FFFF);
            if (!allowed)
                fail("character reference &" + std::string(ref) + "; is not an XML character");
            append_utf8(out, code);
        } else {
            fail("unknown entity &" + std::string(ref) + ";");
        }
        pos_ = end + 1;
    }

    void check_char(char c) const {
        const auto code = static_cast<unsigned char>(c);
        if (code < 0x20 && !is_space(c))
            fail("control character " + std::to_string(code));
    }

    std::string parse_attribute_value() {
        if (pos_ >= text_.size() || (text_[pos_] != '"' && text_[pos_] != '\''))
            fail("expected a quoted attribute value");
        const char quote = text_[pos_++];
        std::string value;
        for (;;) {
            if (pos_ >= text_.size())
                fail("unterminated attribute value");
            const char c = text_[pos_];
            if (c == quote) {
                ++pos_;
                return value;
            }
            if (c == '<')
                fail("'<' inside an attribute value");
            if (c == '&') {
                parse_reference(value);
                continue;
            }
            check_char(c);
            value += is_space(c) ? ' ' : c; // attribute-value normalisation
            ++pos_;
        }
    }

    // At '<' of a start tag: the element's name and attributes; true when it is empty
    // ("/>").
    bool parse_start_tag(XmlElement& element) {
        element.line = line_at(pos_);
        ++pos_;
        element.name = parse_name();
        for (;;) {
            const std::size_t before = pos_;
            skip_space();
            if (pos_ >= text_.size())
                fail("unterminated start tag <" + element.name);
            if (text_[pos_] == '>') {
                ++pos_;
                return false;
            }
            if (starts_with("/>")) {
                pos_ += 2;
                return true;
            }
            if (before == pos_)
                fail("expected whitespace before an attribute in <" + element.name + ">");
            std::string key = parse_name();
            skip_space();
            if (pos_ >= text_.size() || text_[pos_] != '=')
                fail("expected '=' after the attribute " + key);
            ++pos_;
            skip_space();
            std::string value = parse_attribute_value();
            if (element.find_attribute(key))
                fail("attribute " + key + " repeated in <" + element.name + ">");
            element.attributes.emplace_back(std::move(key), std::move(value));
        }
    }

    // The root element and everything inside it, with an explicit stack (no recursion
    // depth limit to hit).
    XmlElement parse_document_element() {
        std::vector<XmlElement> open;
        open.emplace_back();
        if (parse_start_tag(open.back()))
            return std::move(open.back());
        for (;;) {
            if (pos_ >= text_.size())
                fail("end of document inside <" + open.back().name + "> opened on line " +
                     std::to_string(open.back().line));
            const char c = text_[pos_];
            if (c == '<') {
                if (starts_with("</")) {
                    pos_ += 2;
                    const std::string name = parse_name();
                    skip_space();
                    if (pos_ >= text_.size() || text_[pos_] != '>')
                        fail("unterminated end tag </" + name);
                    ++pos_;
                    if (name != open.back().name)
                        fail("</" + name + "> closes <" + open.back().name + "> opened on line " +
                             std::to_string(open.back().line));
                    XmlElement done = std::move(open.back());
                    open.pop_back();
                    if (open.empty())
                        return done;
                    open.back().children.push_back(std::move(done));
                } else if (starts_with("<!--")) {
                    skip_comment();
                } else if (starts_with("<![CDATA[")) {
                    const std::size_t end = text_.find("]]>", pos_ + 9);
                    if (end == std::string_view::npos)
                        fail("unterminated CDATA section");
                    open.back().text += text_.substr(pos_ + 9, end - pos_ - 9);
                    pos_ = end + 3;
                } else if (starts_with("<!")) {
                    fail("unsupported markup declaration");
                } else if (starts_with("<?")) {
                    skip_processing_instruction();
                } else {
                    XmlElement child;
                    if (parse_start_tag(child))
                        open.back().children.push_back(std::move(child));
                    else
                        open.push_back(std::move(child));
                }
            } else if (c == '&') {
                parse_reference(open.back().text);
            } else {
                if (starts_with("]]>"))
                    fail("']]>' in character data");
                check_char(c);
                open.back().text += c;
                ++pos_;
            }
        }
    }
};

inline bool is_blank(std::string_view s) {
    return s.find_first_not_of(" \t\n\r") == std::string_view::npos;
}

inline std::string read_text_file(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw VtkReadError("cannot open " + path.string());
    std::ostringstream buffer;
    buffer << in.rdbuf();
    return buffer.str();
}

inline std::string where(const XmlElement& e) {
    return "line " + std::to_string(e.line) + ": <" + e.name + ">";
}

inline std::size_t parse_count(const XmlElement& e, std::string_view key, bool required) {
    const std::string* text = e.find_attribute(key);
    if (!text) {
        if (required)
            throw VtkReadError(where(e) + " lacks " + std::string(key));
        return 0;
    }
    std::size_t value = 0;
    const auto [p, ec] = std::from_chars(text->data(), text->data() + text->size(), value);
    if (text->empty() || ec != std::errc() || p != text->data() + text->size())
        throw VtkReadError(where(e) + " " + std::string(key) + "=\"" + *text +
                           "\" is not a non-negative integer");
    return value;
}

inline void check_no_text(const XmlElement& e) {
    if (!is_blank(e.text))
        throw VtkReadError(where(e) + " holds unexpected text");
}

// Every child of `e` is one of `allowed`, at most once each.
inline void check_children(const XmlElement& e, std::initializer_list<std::string_view> allowed,
                           bool once = true) {
    std::set<std::string> seen;
    for (const XmlElement& c : e.children) {
        if (std::find(allowed.begin(), allowed.end(), c.name) == allowed.end())
            throw VtkReadError(where(c) + " is not expected inside <" + e.name + ">");
        if (once && !seen.insert(c.name).second)
            throw VtkReadError(where(c) + " appears twice inside <" + e.name + ">");
    }
}

struct IntegerRange {
    bool integer;
    double min;
    double max;
};

inline IntegerRange type_range(const std::string& type, const XmlElement& e) {
    using L64 = std::numeric_limits<std::int64_t>;
    if (type == "Float32" || type == "Float64")
        return {false, 0, 0};
    if (type == "Int8")
        return {true, -128.0, 127.0};
    if (type == "UInt8")
        return {true, 0.0, 255.0};
    if (type == "Int16")
        return {true, -32768.0, 32767.0};
    if (type == "UInt16")
        return {true, 0.0, 65535.0};
    if (type == "Int32")
        return {true, -2147483648.0, 2147483647.0};
    if (type == "UInt32")
        return {true, 0.0, 4294967295.0};
    if (type == "Int64")
        return {true, static_cast<double>(L64::min()), static_cast<double>(L64::max())};
    if (type == "UInt64")
        return {true, 0.0, static_cast<double>(L64::max())};
    throw VtkReadError(where(e) + " has an unknown type \"" + type + "\"");
}

} // namespace vtk_reader_detail

// The element tree of an XML text (well-formed: every opened tag closed in order,
// attributes quoted and unique, entities known, one root). Throws VtkReadError.
inline XmlElement parse_xml(std::string_view text) {
    return vtk_reader_detail::XmlParser(text).parse();
}

// ---------------------------------------------------------------------------------
// VTK PolyData

struct VtkDataArray {
    std::string name;
    std::string type;   // Float64, Int32, Int64, ...
    std::string format; // ascii or appended
    int components = 1;
    std::vector<std::string> component_names; // ComponentName0, ...: none or one each
    std::vector<double> values;               // integer types parsed as integers, exact up to 2^53
    std::size_t line = 0;

    std::size_t tuples() const { return values.size() / static_cast<std::size_t>(components); }
    bool integer() const { return type != "Float32" && type != "Float64"; }
};

// One cell section (Verts, Lines, Strips, Polys): cell c holds the point ids
// connectivity[offsets[c-1] .. offsets[c]) with offsets[-1] = 0.
struct VtkCellBlock {
    std::vector<std::int64_t> connectivity;
    std::vector<std::int64_t> offsets;

    std::size_t size() const { return offsets.size(); }
    std::vector<std::int64_t> cell(std::size_t c) const {
        const auto begin = c == 0 ? 0 : offsets.at(c - 1);
        return {connectivity.begin() + begin, connectivity.begin() + offsets.at(c)};
    }
};

struct VtkFileSummary {
    std::size_t number_of_points = 0;
    std::size_t number_of_verts = 0;
    std::size_t number_of_lines = 0;
    std::size_t number_of_strips = 0;
    std::size_t number_of_polys = 0;
    VtkDataArray points; // 3 components per point
    VtkCellBlock verts, lines, strips, polys;
    std::vector<VtkDataArray> point_data;
    std::vector<VtkDataArray> cell_data; // verts, lines, strips, polys in that order

    std::size_t number_of_cells() const {
        return number_of_verts + number_of_lines + number_of_strips + number_of_polys;
    }
    const VtkDataArray* find_point_array(std::string_view name) const {
        for (const VtkDataArray& a : point_data)
            if (a.name == name)
                return &a;
        return nullptr;
    }
    const VtkDataArray* find_cell_array(std::string_view name) const {
        for (const VtkDataArray& a : cell_data)
            if (a.name == name)
                return &a;
        return nullptr;
    }
    const VtkDataArray& point_array(std::string_view name) const {
        if (const VtkDataArray* a = find_point_array(name))
            return *a;
        throw VtkReadError("no point array named '" + std::string(name) + "'");
    }
    const VtkDataArray& cell_array(std::string_view name) const {
        if (const VtkDataArray* a = find_cell_array(name))
            return *a;
        throw VtkReadError("no cell array named '" + std::string(name) + "'");
    }
};

namespace vtk_reader_detail {

// The raw bytes of a file's <AppendedData encoding="raw"> (after its '_') and how its
// arrays are stored there (the VTKFile's header_type and compressor).
struct AppendedData {
    std::string bytes;
    std::size_t header_size = 4; // UInt32 or UInt64 headers
    bool zlib = false;
};

// The XML of `text` without the raw bytes of its appended data (which are no XML), and
// those bytes. The bytes run from after the '_' to the last </AppendedData>: anything
// before it, the closing tag's text included, may be data.
inline std::pair<std::string, std::string> split_appended_data(std::string_view text) {
    const std::size_t open = text.find("<AppendedData");
    if (open == std::string_view::npos)
        return {std::string(text), {}};
    const std::size_t tag_end = text.find('>', open);
    const std::size_t close = text.rfind("</AppendedData>");
    if (tag_end == std::string_view::npos || close == std::string_view::npos || close < tag_end)
        throw VtkReadError("an <AppendedData> section without its end");
    const std::size_t underscore = text.find_first_not_of(" \t\n\r", tag_end + 1);
    if (underscore == std::string_view::npos || underscore >= close || text[underscore] != '_')
        throw VtkReadError("<AppendedData> does not start its data with '_'");
    std::string xml(text.substr(0, tag_end + 1));
    xml += text.substr(close);
    return {std::move(xml), std::string(text.substr(underscore + 1, close - underscore - 1))};
}

inline std::uint64_t read_little_endian(std::string_view bytes, std::size_t at, std::size_t size) {
    std::uint64_t v = 0;
    for (std::size_t b = 0; b < size; ++b)
        v |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[at + b])) << (8 * b);
    return v;
}

// The uncompressed bytes of the array at `offset` into the appended data: a byte count
// and the bytes; or, compressed, the header [#blocks][block size][last block's size if
// partial, else 0][compressed size of each block] and the zlib streams of the blocks.
inline std::string appended_array_bytes(const AppendedData& data, std::uint64_t offset,
                                        const std::string& what) {
    const std::string_view raw = data.bytes;
    const std::size_t word = data.header_size;
    std::uint64_t at = offset;
    const auto next_word = [&](const char* field) {
        if (at > raw.size() || raw.size() - at < word)
            throw VtkReadError(what + ": the appended data end inside its header (" + field +
                               " at byte " + std::to_string(at) + " of " +
                               std::to_string(raw.size()) + ")");
        const std::uint64_t v = read_little_endian(raw, static_cast<std::size_t>(at), word);
        at += word;
        return v;
    };
    constexpr std::uint64_t limit = std::uint64_t{1} << 32; // bytes: far above any test file
    if (!data.zlib) {
        const std::uint64_t size = next_word("the byte count");
        if (size > raw.size() - at)
            throw VtkReadError(what + ": " + std::to_string(size) +
                               " bytes announced, fewer are left");
        return std::string(
            raw.substr(static_cast<std::size_t>(at), static_cast<std::size_t>(size)));
    }
    const std::uint64_t blocks = next_word("the block count");
    const std::uint64_t block_size = next_word("the block size");
    const std::uint64_t last_size = next_word("the last block's size");
    if (blocks > limit / word || (blocks > 0 && block_size == 0) || last_size > block_size)
        throw VtkReadError(what + ": a compression header that cannot be (" +
                           std::to_string(blocks) + " blocks of " + std::to_string(block_size) +
                           ", the last " + std::to_string(last_size) + ")");
    std::vector<std::uint64_t> compressed(static_cast<std::size_t>(blocks));
    for (std::uint64_t& c : compressed)
        c = next_word("a compressed block size");
    std::string out;
    for (std::size_t b = 0; b < compressed.size(); ++b) {
        const bool last = b + 1 == compressed.size();
        const std::uint64_t expected = last && last_size != 0 ? last_size : block_size;
        if (compressed[b] > raw.size() - at || expected > limit)
            throw VtkReadError(what + ": block " + std::to_string(b) + " (" +
                               std::to_string(compressed[b]) +
                               " compressed bytes) runs past the appended data");
        const std::size_t begin = out.size();
        out.resize(begin + static_cast<std::size_t>(expected));
        uLongf size = static_cast<uLongf>(expected);
        const int status = uncompress(reinterpret_cast<Bytef*>(out.data() + begin), &size,
                                      reinterpret_cast<const Bytef*>(raw.data() + at),
                                      static_cast<uLong>(compressed[b]));
        if (status != Z_OK || size != expected)
            throw VtkReadError(what + ": block " + std::to_string(b) + " does not inflate to " +
                               std::to_string(expected) + " bytes (zlib: " + zError(status) + ")");
        at += compressed[b];
    }
    return out;
}

// The values of `bytes` (little-endian `type`s), as doubles.
inline void decode_values(VtkDataArray& array, std::string_view bytes, const IntegerRange& range,
                          const std::string& what) {
    const std::size_t size = array.type.ends_with("64")   ? 8
                             : array.type.ends_with("32") ? 4
                             : array.type.ends_with("16") ? 2
                                                          : 1;
    if (bytes.size() % size != 0)
        throw VtkReadError(what + ": " + std::to_string(bytes.size()) +
                           " bytes, not a whole number of " + array.type + " values");
    const bool is_signed = array.type.starts_with("Int");
    for (std::size_t at = 0; at < bytes.size(); at += size) {
        const std::uint64_t bits = read_little_endian(bytes, at, size);
        double v = 0;
        if (array.type == "Float64")
            v = std::bit_cast<double>(bits);
        else if (array.type == "Float32")
            v = std::bit_cast<float>(static_cast<std::uint32_t>(bits));
        else if (is_signed && size < 8 && (bits >> (8 * size - 1)) != 0)
            v = static_cast<double>(static_cast<std::int64_t>(bits) -
                                    (std::int64_t{1} << (8 * size))); // sign-extended
        else if (is_signed)
            v = static_cast<double>(static_cast<std::int64_t>(bits));
        else
            v = static_cast<double>(bits);
        if (!range.integer && !std::isfinite(v))
            throw VtkReadError(what + " value " + std::to_string(array.values.size()) +
                               " is not finite");
        array.values.push_back(v);
    }
}

inline VtkDataArray parse_data_array(const XmlElement& e, const AppendedData* appended) {
    if (e.name != "DataArray")
        throw VtkReadError(where(e) + " where a <DataArray> was expected");
    if (!e.children.empty())
        throw VtkReadError(where(e) + " holds elements");
    VtkDataArray array;
    array.line = e.line;
    array.type = e.attribute("type");
    if (const std::string* name = e.find_attribute("Name"))
        array.name = *name;
    const std::size_t components =
        e.find_attribute("NumberOfComponents") ? parse_count(e, "NumberOfComponents", true) : 1;
    if (components < 1 || components > 1024)
        throw VtkReadError(where(e) + " NumberOfComponents " + std::to_string(components) +
                           " is out of range");
    array.components = static_cast<int>(components);
    for (std::size_t c = 0; c < components; ++c)
        if (const std::string* n = e.find_attribute("ComponentName" + std::to_string(c)))
            array.component_names.push_back(*n);
    if (!array.component_names.empty() && array.component_names.size() != components)
        throw VtkReadError(where(e) + " '" + array.name + "' names " +
                           std::to_string(array.component_names.size()) + " of its " +
                           std::to_string(components) + " components");
    array.format = e.attribute("format");
    const IntegerRange range = type_range(array.type, e);
    if (array.format == "appended") {
        if (!appended)
            throw VtkReadError(where(e) + " format=\"appended\" in a file without <AppendedData>");
        if (!is_blank(e.text))
            throw VtkReadError(where(e) + " is appended but holds text");
        const std::string what = where(e) + " '" + array.name + "'";
        decode_values(array, appended_array_bytes(*appended, parse_count(e, "offset", true), what),
                      range, what);
        if (array.values.size() % components != 0)
            throw VtkReadError(what + " has " + std::to_string(array.values.size()) +
                               " values, not a multiple of " + std::to_string(components) +
                               " components");
        return array;
    }
    if (array.format != "ascii")
        throw VtkReadError(where(e) + " format=\"" + array.format +
                           "\": only ascii and appended are read");

    const std::string_view text = e.text;
    std::size_t k = 0;
    while (k < text.size()) {
        while (k < text.size() && is_blank(text.substr(k, 1)))
            ++k;
        if (k == text.size())
            break;
        std::size_t end = k;
        while (end < text.size() && !is_blank(text.substr(end, 1)))
            ++end;
        const std::string_view token = text.substr(k, end - k);
        const std::string context = where(e) + " '" + array.name + "' value " +
                                    std::to_string(array.values.size()) + " \"" +
                                    std::string(token) + "\"";
        if (range.integer) {
            std::int64_t v = 0;
            const auto [p, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
            if (ec != std::errc() || p != token.data() + token.size())
                throw VtkReadError(context + " is not an integer");
            const auto d = static_cast<double>(v);
            if (d < range.min || d > range.max)
                throw VtkReadError(context + " is out of range for " + array.type);
            array.values.push_back(d);
        } else {
            double v = 0;
            const auto [p, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
            if (ec != std::errc() || p != token.data() + token.size())
                throw VtkReadError(context + " is not a number");
            if (!std::isfinite(v))
                throw VtkReadError(context + " is not finite");
            array.values.push_back(v);
        }
        k = end;
    }
    if (array.values.size() % components != 0)
        throw VtkReadError(where(e) + " '" + array.name + "' has " +
                           std::to_string(array.values.size()) + " values, not a multiple of " +
                           std::to_string(components) + " components");
    return array;
}

inline std::vector<VtkDataArray> parse_attribute_section(const XmlElement& e, std::size_t tuples,
                                                         const AppendedData* appended) {
    check_no_text(e);
    std::vector<VtkDataArray> arrays;
    std::set<std::string> names;
    for (const XmlElement& c : e.children) {
        VtkDataArray a = parse_data_array(c, appended);
        if (a.name.empty())
            throw VtkReadError(where(c) + " inside <" + e.name + "> has no Name");
        if (!names.insert(a.name).second)
            throw VtkReadError(where(c) + " name '" + a.name + "' repeated in <" + e.name + ">");
        if (a.tuples() != tuples)
            throw VtkReadError(where(c) + " '" + a.name + "' has " + std::to_string(a.tuples()) +
                               " tuples (" + std::to_string(a.values.size()) +
                               " values), expected " + std::to_string(tuples) + " x " +
                               std::to_string(a.components));
        arrays.push_back(std::move(a));
    }
    return arrays;
}

inline VtkCellBlock parse_cells(const XmlElement* e, std::size_t count, std::size_t points,
                                std::size_t min_points_per_cell, const char* section,
                                const AppendedData* appended) {
    VtkCellBlock block;
    if (!e) {
        if (count != 0)
            throw VtkReadError(std::string("NumberOf") + section + " is " + std::to_string(count) +
                               " but there is no <" + section + "> section");
        return block;
    }
    check_no_text(*e);
    check_children(*e, {"DataArray"}, false);
    const VtkDataArray* connectivity = nullptr;
    const VtkDataArray* offsets = nullptr;
    std::vector<VtkDataArray> arrays;
    arrays.reserve(e->children.size());
    for (const XmlElement& c : e->children)
        arrays.push_back(parse_data_array(c, appended));
    for (const VtkDataArray& a : arrays) {
        const VtkDataArray** slot = a.name == "connectivity" ? &connectivity
                                    : a.name == "offsets"    ? &offsets
                                                             : nullptr;
        if (!slot)
            throw VtkReadError(where(*e) + " holds an unexpected array '" + a.name + "'");
        if (*slot)
            throw VtkReadError(where(*e) + " holds two '" + a.name + "' arrays");
        if (!a.integer() || a.components != 1)
            throw VtkReadError(where(*e) + " '" + a.name + "' must be a 1-component integer array");
        *slot = &a;
    }
    if (!connectivity || !offsets)
        throw VtkReadError(where(*e) + " needs a connectivity and an offsets array");
    block.connectivity.assign(connectivity->values.begin(), connectivity->values.end());
    block.offsets.assign(offsets->values.begin(), offsets->values.end());
    if (block.offsets.size() != count)
        throw VtkReadError(where(*e) + " has " + std::to_string(block.offsets.size()) +
                           " offsets, expected NumberOf" + section + " = " + std::to_string(count));
    std::int64_t previous = 0;
    for (std::size_t c = 0; c < block.offsets.size(); ++c) {
        if (block.offsets[c] - previous < static_cast<std::int64_t>(min_points_per_cell))
            throw VtkReadError(where(*e) + " cell " + std::to_string(c) + " has " +
                               std::to_string(block.offsets[c] - previous) +
                               " points, expected at least " + std::to_string(min_points_per_cell));
        previous = block.offsets[c];
    }
    if (static_cast<std::size_t>(previous) != block.connectivity.size())
        throw VtkReadError(where(*e) + " offsets end at " + std::to_string(previous) + " but " +
                           std::to_string(block.connectivity.size()) +
                           " connectivity entries are given");
    for (std::size_t k = 0; k < block.connectivity.size(); ++k)
        if (block.connectivity[k] < 0 || static_cast<std::size_t>(block.connectivity[k]) >= points)
            throw VtkReadError(where(*e) + " connectivity entry " + std::to_string(k) + " = " +
                               std::to_string(block.connectivity[k]) + " is not a point id (" +
                               std::to_string(points) + " points)");
    return block;
}

inline const XmlElement* only_child(const XmlElement& e, std::string_view name) {
    const auto found = e.children_named(name);
    return found.empty() ? nullptr : found.front();
}

inline void check_vtk_file(const XmlElement& root, std::string_view type) {
    if (root.name != "VTKFile")
        throw VtkReadError(where(root) + " is not <VTKFile>");
    if (root.attribute("type") != type)
        throw VtkReadError(where(root) + " type=\"" + root.attribute("type") + "\", expected \"" +
                           std::string(type) + "\"");
    root.attribute("version");
    const std::string& order = root.attribute("byte_order");
    if (order != "LittleEndian" && order != "BigEndian")
        throw VtkReadError(where(root) + " byte_order=\"" + order + "\"");
    check_no_text(root);
}

// The appended data of a VTKFile: its bytes and how they are stored; none (nullopt)
// without an <AppendedData>.
inline std::optional<AppendedData> appended_data(const XmlElement& root, std::string bytes) {
    const XmlElement* section = only_child(root, "AppendedData");
    if (!section)
        return std::nullopt;
    if (section->attribute("encoding") != "raw")
        throw VtkReadError(where(*section) + " encoding=\"" + section->attribute("encoding") +
                           "\": only raw is read");
    AppendedData data;
    data.bytes = std::move(bytes);
    const std::string* header = root.find_attribute("header_type");
    if (header && *header != "UInt32" && *header != "UInt64")
        throw VtkReadError(where(root) + " header_type=\"" + *header + "\"");
    data.header_size = header && *header == "UInt64" ? 8 : 4;
    if (const std::string* compressor = root.find_attribute("compressor")) {
        if (*compressor != "vtkZLibDataCompressor")
            throw VtkReadError(where(root) + " compressor=\"" + *compressor +
                               "\": only vtkZLibDataCompressor is read");
        data.zlib = true;
    }
    if (root.attribute("byte_order") != "LittleEndian")
        throw VtkReadError(where(root) + " binary data in byte_order=\"" +
                           root.attribute("byte_order") + "\": only LittleEndian is read");
    return data;
}

} // namespace vtk_reader_detail

// A .vtp file's bytes: one Piece of PolyData with ascii or appended arrays, checked as
// VTK would read it.
inline VtkFileSummary parse_vtp(std::string_view text) {
    using namespace vtk_reader_detail;
    auto [xml, bytes] = split_appended_data(text);
    const XmlElement root = parse_xml(xml);
    check_vtk_file(root, "PolyData");
    check_children(root, {"PolyData", "AppendedData"});
    const std::optional<AppendedData> appended_section = appended_data(root, std::move(bytes));
    const AppendedData* appended = appended_section ? &*appended_section : nullptr;
    const XmlElement* poly = only_child(root, "PolyData");
    if (!poly)
        throw VtkReadError(where(root) + " has no <PolyData>");
    check_no_text(*poly);
    check_children(*poly, {"Piece"}, false);
    if (poly->children.size() != 1)
        throw VtkReadError(where(*poly) + " has " + std::to_string(poly->children.size()) +
                           " pieces, expected 1");
    const XmlElement& piece = poly->children.front();
    check_no_text(piece);
    check_children(piece, {"PointData", "CellData", "Points", "Verts", "Lines", "Strips", "Polys"});

    VtkFileSummary s;
    s.number_of_points = parse_count(piece, "NumberOfPoints", true);
    s.number_of_verts = parse_count(piece, "NumberOfVerts", false);
    s.number_of_lines = parse_count(piece, "NumberOfLines", false);
    s.number_of_strips = parse_count(piece, "NumberOfStrips", false);
    s.number_of_polys = parse_count(piece, "NumberOfPolys", false);

    if (const XmlElement* points = only_child(piece, "Points")) {
        check_no_text(*points);
        if (points->children.size() != 1)
            throw VtkReadError(where(*points) + " must hold exactly one <DataArray>");
        s.points = parse_data_array(points->children.front(), appended);
        if (s.points.integer() || s.points.components != 3)
            throw VtkReadError(where(*points) + " must be a 3-component Float32/Float64 array");
        if (s.points.tuples() != s.number_of_points)
            throw VtkReadError(
                where(*points) + " has " + std::to_string(s.points.tuples()) +
                " points, expected NumberOfPoints = " + std::to_string(s.number_of_points));
    } else if (s.number_of_points != 0) {
        throw VtkReadError(where(piece) + " has NumberOfPoints = " +
                           std::to_string(s.number_of_points) + " but no <Points>");
    }

    const std::size_t n = s.number_of_points;
    s.verts = parse_cells(only_child(piece, "Verts"), s.number_of_verts, n, 1, "Verts", appended);
    s.lines = parse_cells(only_child(piece, "Lines"), s.number_of_lines, n, 2, "Lines", appended);
    s.strips =
        parse_cells(only_child(piece, "Strips"), s.number_of_strips, n, 3, "Strips", appended);
    s.polys = parse_cells(only_child(piece, "Polys"), s.number_of_polys, n, 3, "Polys", appended);
    if (const XmlElement* pd = only_child(piece, "PointData"))
        s.point_data = parse_attribute_section(*pd, n, appended);
    if (const XmlElement* cd = only_child(piece, "CellData"))
        s.cell_data = parse_attribute_section(*cd, s.number_of_cells(), appended);
    return s;
}

inline VtkFileSummary read_vtp(const std::filesystem::path& path) {
    const std::string text = vtk_reader_detail::read_text_file(path);
    try {
        return parse_vtp(text);
    } catch (const VtkReadError& e) {
        throw VtkReadError(path.string() + ": " + e.what());
    }
}

// ---------------------------------------------------------------------------------
// VTK collections (.pvd)

struct PvdEntry {
    double timestep = 0.0;
    std::string group;
    int part = 0;
    std::string file; // as written: relative to the .pvd's directory
};

inline std::vector<PvdEntry> parse_pvd(std::string_view text) {
    using namespace vtk_reader_detail;
    const XmlElement root = parse_xml(text);
    check_vtk_file(root, "Collection");
    check_children(root, {"Collection"});
    const XmlElement* collection = only_child(root, "Collection");
    if (!collection)
        throw VtkReadError(where(root) + " has no <Collection>");
    check_no_text(*collection);
    check_children(*collection, {"DataSet"}, false);
    std::vector<PvdEntry> entries;
    for (const XmlElement& d : collection->children) {
        check_no_text(d);
        if (!d.children.empty())
            throw VtkReadError(where(d) + " holds elements");
        PvdEntry entry;
        const std::string& t = d.attribute("timestep");
        const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), entry.timestep);
        if (t.empty() || ec != std::errc() || p != t.data() + t.size() ||
            !std::isfinite(entry.timestep))
            throw VtkReadError(where(d) + " timestep=\"" + t + "\" is not a finite number");
        if (const std::string* g = d.find_attribute("group"))
            entry.group = *g;
        if (d.find_attribute("part")) {
            const std::size_t part = parse_count(d, "part", true);
            if (part > static_cast<std::size_t>(std::numeric_limits<int>::max()))
                throw VtkReadError(where(d) + " part is out of range");
            entry.part = static_cast<int>(part);
        }
        entry.file = d.attribute("file");
        if (entry.file.empty())
            throw VtkReadError(where(d) + " has an empty file name");
        entries.push_back(std::move(entry));
    }
    return entries;
}

inline std::vector<PvdEntry> read_pvd(const std::filesystem::path& path) {
    const std::string text = vtk_reader_detail::read_text_file(path);
    try {
        return parse_pvd(text);
    } catch (const VtkReadError& e) {
        throw VtkReadError(path.string() + ": " + e.what());
    }
}

// Every dataset a .pvd lists, read with read_vtp (file names relative to the .pvd's
// directory), in the order listed.
inline std::vector<VtkFileSummary> read_pvd_datasets(const std::filesystem::path& pvd_path) {
    std::vector<VtkFileSummary> out;
    for (const PvdEntry& entry : read_pvd(pvd_path))
        out.push_back(read_vtp(pvd_path.parent_path() / entry.file));
    return out;
}

} // namespace hfdem::test
