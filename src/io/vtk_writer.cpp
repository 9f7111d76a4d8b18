#include "io/vtk_writer.hpp"

#include "io/atomic_file.hpp"
#include "io/binary_codec.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string_view>
#include <utility>
#include <zlib.h>

namespace hfdem {

namespace {

std::invalid_argument vtk_error(const std::string& what) {
    return std::invalid_argument("VTK output: " + what);
}

// Shortest text that reads back to the same double (std::to_chars without precision).
void append_number(std::string& out, double value) {
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    out.append(buffer, result.ptr);
}

void append_integer(std::string& out, std::int64_t value) {
    char buffer[24];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    out.append(buffer, result.ptr);
}

std::string number_text(double value) {
    std::string out;
    append_number(out, value);
    return out;
}

// Length of the UTF-8 sequence starting at text[k], or 0 when it is not valid UTF-8
// (overlong forms, surrogates and code points above U+10FFFF included).
std::size_t utf8_sequence_length(std::string_view text, std::size_t k) {
    const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
    const unsigned char lead = byte(k);
    std::size_t length = 0;
    std::uint32_t code = 0;
    std::uint32_t minimum = 0;
    if (lead < 0x80)
        return 1;
    if ((lead & 0xE0) == 0xC0) {
        length = 2;
        code = lead & 0x1F;
        minimum = 0x80;
    } else if ((lead & 0xF0) == 0xE0) {
        length = 3;
        code = lead & 0x0F;
        minimum = 0x800;
    } else if ((lead & 0xF8) == 0xF0) {
        length = 4;
        code = lead & 0x07;
        minimum = 0x10000;
    } else {
        return 0;
    }
    if (k + length > text.size())
        return 0;
    for (std::size_t i = 1; i < length; ++i) {
        if ((byte(k + i) & 0xC0) != 0x80)
            return 0;
        code = (code << 6) | (byte(k + i) & 0x3F);
    }
    if (code < minimum || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF))
        return 0;
    return length;
}

// `text` as an XML attribute value: the five special characters as entities, tab and
// line breaks as character references (a parser would turn them into spaces
// otherwise). Throws on text XML 1.0 cannot carry: other control characters, invalid
// UTF-8.
std::string xml_attribute(std::string_view text, std::string_view what) {
    std::string out;
    out.reserve(text.size());
    for (std::size_t k = 0; k < text.size();) {
        const char c = text[k];
        const auto code = static_cast<unsigned char>(c);
        if (code >= 0x80) {
            const std::size_t length = utf8_sequence_length(text, k);
            if (length == 0)
                throw vtk_error(std::string(what) + " '" + std::string(text) +
                                "' is not valid UTF-8 (byte " + std::to_string(k) + ")");
            out.append(text.substr(k, length));
            k += length;
            continue;
        }
        switch (c) {
        case '&':
            out += "&amp;";
            break;
        case '<':
            out += "&lt;";
            break;
        case '>':
            out += "&gt;";
            break;
        case '"':
            out += "&quot;";
            break;
        case '\'':
            out += "&apos;";
            break;
        case '\t':
            out += "&#9;";
            break;
        case '\n':
            out += "&#10;";
            break;
        case '\r':
            out += "&#13;";
            break;
        default:
            if (code < 0x20 || code == 0x7F)
                throw vtk_error(std::string(what) + " '" + std::string(text) +
                                "' holds control character " + std::to_string(code) + " at byte " +
                                std::to_string(k) + ", which XML cannot carry");
            out += c;
        }
        ++k;
    }
    return out;
}

void check_arrays(const std::vector<VtkArray>& arrays, std::size_t count, const char* section,
                  const char* unit) {
    std::set<std::string_view> names;
    for (const VtkArray& array : arrays) {
        if (array.name.empty())
            throw vtk_error(std::string(section) + " array with an empty name");
        if (!names.insert(array.name).second)
            throw vtk_error(std::string(section) + " array name '" + array.name +
                            "' appears twice");
        if (array.components < 1)
            throw vtk_error(std::string(section) + " array '" + array.name + "' has " +
                            std::to_string(array.components) + " components, expected >= 1");
        const std::size_t components = static_cast<std::size_t>(array.components);
        if (!array.component_names.empty() && array.component_names.size() != components)
            throw vtk_error(std::string(section) + " array '" + array.name + "' has " +
                            std::to_string(array.component_names.size()) +
                            " component names, expected none or " + std::to_string(components));
        for (const std::string& c : array.component_names)
            if (c.empty())
                throw vtk_error(std::string(section) + " array '" + array.name +
                                "' has an empty component name");
        const std::size_t expected = count * components;
        if (array.values.size() != expected)
            throw vtk_error(std::string(section) + " array '" + array.name + "' has " +
                            std::to_string(array.values.size()) + " values, expected " +
                            std::to_string(expected) + " (" + std::to_string(count) + " " + unit +
                            " x " + std::to_string(components) + " components)");
        for (std::size_t k = 0; k < array.values.size(); ++k) {
            const double v = array.values[k];
            if (!std::isfinite(v))
                throw vtk_error(std::string(section) + " array '" + array.name + "' value " +
                                std::to_string(k) + " (tuple " + std::to_string(k / components) +
                                ", component " + std::to_string(k % components) +
                                ") is not finite: " + number_text(v));
            if (array.integer &&
                (v != std::trunc(v) || v < std::numeric_limits<std::int32_t>::min() ||
                 v > std::numeric_limits<std::int32_t>::max()))
                throw vtk_error(std::string(section) + " array '" + array.name + "' value " +
                                std::to_string(k) + " = " + number_text(v) +
                                " is not an Int32 integer");
        }
    }
}

void check_point_ids(std::span<const std::int32_t> ids, std::size_t points, const char* what) {
    for (std::size_t k = 0; k < ids.size(); ++k)
        if (ids[k] < 0 || static_cast<std::size_t>(ids[k]) >= points)
            throw vtk_error(std::string(what) + " entry " + std::to_string(k) + " = " +
                            std::to_string(ids[k]) + " is not a point id (" +
                            std::to_string(points) + " points)");
}

void check_polydata(const VtkPolyData& data) {
    for (std::size_t k = 0; k < data.points.size(); ++k)
        if (!std::isfinite(data.points[k].x) || !std::isfinite(data.points[k].y))
            throw vtk_error("point " + std::to_string(k) + " (" + number_text(data.points[k].x) +
                            ", " + number_text(data.points[k].y) + ") is not finite");
    if (data.line_connectivity.size() % 2 != 0)
        throw vtk_error("line_connectivity has " + std::to_string(data.line_connectivity.size()) +
                        " entries, expected pairs (an even number)");
    check_point_ids(data.line_connectivity, data.points.size(), "line_connectivity");
    std::int64_t previous = 0;
    for (std::size_t p = 0; p < data.polygon_offsets.size(); ++p) {
        const std::int64_t end = data.polygon_offsets[p];
        if (end < previous + 3)
            throw vtk_error("polygon " + std::to_string(p) + " ends at offset " +
                            std::to_string(end) + " after " + std::to_string(previous) +
                            ": a polygon needs at least 3 vertices");
        previous = end;
    }
    if (static_cast<std::size_t>(previous) != data.polygon_connectivity.size())
        throw vtk_error("polygon_offsets end at " + std::to_string(previous) +
                        " but polygon_connectivity has " +
                        std::to_string(data.polygon_connectivity.size()) + " entries");
    check_point_ids(data.polygon_connectivity, data.points.size(), "polygon_connectivity");
    check_arrays(data.point_data, data.points.size(), "point", "points");
    check_arrays(data.cell_data, data.cell_count(), "cell", "cells");
}

// How an array's values are stored in the file. Every value is finite and, for the
// integer types, integral and in range (check_polydata, or made so by the writer).
enum class Stored { float64, int32, int64 };

const char* stored_type_name(Stored type) {
    switch (type) {
    case Stored::float64:
        return "Float64";
    case Stored::int32:
        return "Int32";
    case Stored::int64:
        return "Int64";
    }
    return "";
}

// VTK's own block size: the uncompressed size of every block but the last.
constexpr std::size_t zlib_block_size = 32768;

// `bytes` as VTK's compressed data: the header [#blocks][block size][size of the last
// block if it is partial, else 0][compressed size of each block] (UInt64, the
// header_type) and the zlib streams of the blocks, one after the other. An empty array
// is the header (0, block size, 0) alone, as VTK writes it.
void append_compressed(std::string& appended, std::string_view bytes) {
    const std::size_t blocks = (bytes.size() + zlib_block_size - 1) / zlib_block_size;
    std::string streams;
    std::vector<std::uint64_t> stream_sizes;
    stream_sizes.reserve(blocks);
    for (std::size_t b = 0; b < blocks; ++b) {
        const std::string_view block = bytes.substr(b * zlib_block_size, zlib_block_size);
        uLongf size = compressBound(static_cast<uLong>(block.size()));
        const std::size_t at = streams.size();
        streams.resize(at + size);
        const int status = compress2(reinterpret_cast<Bytef*>(streams.data() + at), &size,
                                     reinterpret_cast<const Bytef*>(block.data()),
                                     static_cast<uLong>(block.size()), Z_DEFAULT_COMPRESSION);
        if (status != Z_OK)
            throw std::runtime_error(std::string("VTK output: zlib compress2 failed: ") +
                                     zError(status));
        streams.resize(at + size);
        stream_sizes.push_back(size);
    }
    BinaryWriter header(appended);
    header.count(blocks);
    header.count(zlib_block_size);
    header.count(bytes.size() % zlib_block_size);
    for (const std::uint64_t size : stream_sizes)
        header.u64(size);
    appended += streams;
}

// The DataArray elements of one file, in the file's encoding: for ascii the values
// inside the element, on lines of `per_line` numbers (one tuple per line for vectors);
// for binary an empty element pointing (offset) into the appended data, which
// collects every array's compressed bytes for the end of the file.
class DataArrayWriter {
  public:
    DataArrayWriter(std::string& xml, VtkEncoding encoding) : xml_(xml), encoding_(encoding) {}

    // `name` and `component_names` as XML attribute values (escaped already); `components`
    // 0 for the 1-component arrays of a cell section, which VTK writes without
    // NumberOfComponents.
    template <class T>
    void write(Stored type, std::string_view name, int components,
               const std::vector<std::string>& component_names, std::span<const T> values) {
        xml_ += "        <DataArray type=\"";
        xml_ += stored_type_name(type);
        xml_ += "\" Name=\"";
        xml_ += name;
        xml_ += '"';
        if (components != 0) {
            xml_ += " NumberOfComponents=\"";
            append_integer(xml_, components);
            xml_ += '"';
        }
        for (std::size_t c = 0; c < component_names.size(); ++c) {
            xml_ += " ComponentName";
            append_integer(xml_, static_cast<std::int64_t>(c));
            xml_ += "=\"";
            xml_ += component_names[c];
            xml_ += '"';
        }
        if (encoding_ == VtkEncoding::ascii) {
            xml_ += " format=\"ascii\">\n";
            append_text(type, std::max(components, 1), values);
            xml_ += "        </DataArray>\n";
            return;
        }
        xml_ += " format=\"appended\" offset=\"";
        append_integer(xml_, static_cast<std::int64_t>(appended_.size()));
        xml_ += "\"/>\n";
        bytes_.clear();
        BinaryWriter out(bytes_);
        for (const T v : values) {
            if (type == Stored::float64)
                out.f64(static_cast<double>(v));
            else if (type == Stored::int32)
                out.i32(static_cast<std::int32_t>(v));
            else
                out.i64(static_cast<std::int64_t>(v));
        }
        append_compressed(appended_, bytes_);
    }

    // The AppendedData element (binary), the end of the file's XML.
    void finish() {
        if (encoding_ == VtkEncoding::ascii)
            return;
        xml_ += "  <AppendedData encoding=\"raw\">\n   _";
        xml_ += appended_;
        xml_ += "\n  </AppendedData>\n";
    }

  private:
    template <class T> void append_text(Stored type, int components, std::span<const T> values) {
        const std::size_t per_line = components == 1 ? 6 : static_cast<std::size_t>(components);
        for (std::size_t k = 0; k < values.size(); ++k) {
            xml_ += k % per_line == 0 ? "          " : " ";
            if (type == Stored::float64)
                append_number(xml_, static_cast<double>(values[k]));
            else
                append_integer(xml_, static_cast<std::int64_t>(values[k]));
            if (k % per_line == per_line - 1 || k + 1 == values.size())
                xml_ += '\n';
        }
    }

    std::string& xml_;
    VtkEncoding encoding_;
    std::string appended_;
    std::string bytes_; // one array's uncompressed bytes
};

std::vector<std::string> escaped_component_names(const VtkArray& array) {
    std::vector<std::string> out;
    for (const std::string& c : array.component_names)
        out.push_back(xml_attribute(c, "component name"));
    return out;
}

// One cell section (Verts, Lines, Strips, Polys): connectivity and end offsets. VTK
// itself writes every section, empty ones too.
void append_cells(std::string& out, DataArrayWriter& arrays, const char* section,
                  std::span<const std::int64_t> connectivity,
                  std::span<const std::int64_t> offsets) {
    out += "      <";
    out += section;
    out += ">\n";
    arrays.write(Stored::int64, "connectivity", 0, {}, connectivity);
    arrays.write(Stored::int64, "offsets", 0, {}, offsets);
    out += "      </";
    out += section;
    out += ">\n";
}

void append_attribute_section(std::string& out, DataArrayWriter& writer, const char* section,
                              const std::vector<VtkArray>& arrays) {
    out += "      <";
    out += section;
    out += ">\n";
    for (const VtkArray& array : arrays)
        writer.write(array.integer ? Stored::int32 : Stored::float64,
                     xml_attribute(array.name, "array name"), array.components,
                     escaped_component_names(array), std::span<const double>(array.values));
    out += "      </";
    out += section;
    out += ">\n";
}

std::int32_t point_id(std::size_t k) {
    if (k > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
        throw vtk_error("more than 2^31 - 1 points");
    return static_cast<std::int32_t>(k);
}

} // namespace

VtkArray vtk_scalars(std::string name, std::span<const double> values) {
    return VtkArray{
        std::move(name), std::vector<double>(values.begin(), values.end()), 1, false, {}};
}

VtkArray vtk_vectors(std::string name, std::span<const Vec2> values) {
    VtkArray array{std::move(name), {}, 3, false, {"x", "y", "z"}};
    array.values.reserve(3 * values.size());
    for (const Vec2 v : values) {
        array.values.push_back(v.x);
        array.values.push_back(v.y);
        array.values.push_back(0.0);
    }
    return array;
}

VtkArray vtk_tuples(std::string name, std::vector<double> values,
                    std::vector<std::string> component_names) {
    const int components = static_cast<int>(component_names.size());
    return VtkArray{std::move(name), std::move(values), components, false,
                    std::move(component_names)};
}

VtkArray vtk_integers(std::string name, std::span<const std::int32_t> values) {
    return VtkArray{
        std::move(name), std::vector<double>(values.begin(), values.end()), 1, true, {}};
}

std::string vtp_text(const VtkPolyData& data, VtkEncoding encoding) {
    check_polydata(data);
    const std::size_t n = data.points.size();

    std::string out;
    out.reserve(256 + (encoding == VtkEncoding::ascii ? 64 : 16) * n);
    out += "<?xml version=\"1.0\"?>\n";
    out += "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
           "header_type=\"UInt64\"";
    if (encoding == VtkEncoding::binary)
        out += " compressor=\"vtkZLibDataCompressor\"";
    out += ">\n";
    out += "  <PolyData>\n";
    out += "    <Piece NumberOfPoints=\"";
    append_integer(out, static_cast<std::int64_t>(n));
    out += "\" NumberOfVerts=\"";
    append_integer(out, static_cast<std::int64_t>(data.vertex_count()));
    out += "\" NumberOfLines=\"";
    append_integer(out, static_cast<std::int64_t>(data.line_count()));
    out += "\" NumberOfStrips=\"0\" NumberOfPolys=\"";
    append_integer(out, static_cast<std::int64_t>(data.polygon_count()));
    out += "\">\n";

    DataArrayWriter arrays(out, encoding);
    append_attribute_section(out, arrays, "PointData", data.point_data);
    append_attribute_section(out, arrays, "CellData", data.cell_data);

    std::vector<double> xyz;
    xyz.reserve(3 * n);
    for (const Vec2 p : data.points)
        xyz.insert(xyz.end(), {p.x, p.y, 0.0});
    out += "      <Points>\n";
    arrays.write(Stored::float64, "Points", 3, {}, std::span<const double>(xyz));
    out += "      </Points>\n";

    std::vector<std::int64_t> connectivity;
    std::vector<std::int64_t> offsets;
    for (std::size_t k = 0; k < data.vertex_count(); ++k) {
        connectivity.push_back(static_cast<std::int64_t>(k));
        offsets.push_back(static_cast<std::int64_t>(k + 1));
    }
    append_cells(out, arrays, "Verts", connectivity, offsets);

    connectivity.assign(data.line_connectivity.begin(), data.line_connectivity.end());
    offsets.clear();
    for (std::size_t k = 0; k < data.line_count(); ++k)
        offsets.push_back(static_cast<std::int64_t>(2 * (k + 1)));
    append_cells(out, arrays, "Lines", connectivity, offsets);

    append_cells(out, arrays, "Strips", {}, {});

    connectivity.assign(data.polygon_connectivity.begin(), data.polygon_connectivity.end());
    offsets.assign(data.polygon_offsets.begin(), data.polygon_offsets.end());
    append_cells(out, arrays, "Polys", connectivity, offsets);

    out += "    </Piece>\n";
    out += "  </PolyData>\n";
    arrays.finish();
    out += "</VTKFile>\n";
    return out;
}

void write_vtp(const std::filesystem::path& path, const VtkPolyData& data, VtkEncoding encoding) {
    write_file_atomically(path, vtp_text(data, encoding));
}

PvdSeries::PvdSeries(std::filesystem::path pvd_path) : path_(std::move(pvd_path)) {}

void PvdSeries::add(double time, const std::string& relative_file, int part) {
    if (!std::isfinite(time))
        throw vtk_error("pvd entry '" + relative_file + "' has a non-finite time " +
                        number_text(time));
    if (relative_file.empty())
        throw vtk_error("pvd entry at time " + number_text(time) + " has an empty file name");
    if (std::filesystem::path(relative_file).is_absolute())
        throw vtk_error("pvd entry file '" + relative_file +
                        "' is absolute, expected a name relative to the .pvd");
    if (part < 0)
        throw vtk_error("pvd entry '" + relative_file + "' has part " + std::to_string(part) +
                        ", expected >= 0");
    // Checked now rather than at write(): the file must stay writable after any add.
    xml_attribute(relative_file, "pvd entry file");
    if (!entries_.empty() && time < entries_.back().time)
        throw vtk_error("pvd entry '" + relative_file + "' at time " + number_text(time) +
                        " is earlier than the last entry's time " +
                        number_text(entries_.back().time));
    for (const Entry& e : entries_)
        if (e.time == time && e.part == part)
            throw vtk_error("pvd entry '" + relative_file + "': time " + number_text(time) +
                            " part " + std::to_string(part) + " is already listed ('" + e.file +
                            "')");
    entries_.push_back(Entry{time, relative_file, part});
}

std::string PvdSeries::text() const {
    std::string out = "<?xml version=\"1.0\"?>\n"
                      "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
                      "  <Collection>\n";
    for (const Entry& e : entries_) {
        out += "    <DataSet timestep=\"";
        append_number(out, e.time);
        out += "\" group=\"\" part=\"";
        append_integer(out, e.part);
        out += "\" file=\"";
        out += xml_attribute(e.file, "pvd entry file");
        out += "\"/>\n";
    }
    out += "  </Collection>\n"
           "</VTKFile>\n";
    return out;
}

void PvdSeries::write() const {
    write_file_atomically(path_, text());
}

VtkPolyData particles_polydata(std::span<const Vec2> position, std::span<const double> radius) {
    if (radius.size() != position.size())
        throw vtk_error("particles: radius has " + std::to_string(radius.size()) +
                        " values, expected " + std::to_string(position.size()) +
                        " (one per position)");
    point_id(position.size());
    VtkPolyData data;
    data.points.assign(position.begin(), position.end());
    data.vertices = true;
    data.point_data.push_back(vtk_scalars("radius_m", radius));
    return data;
}

VtkPolyData segments_polydata(std::span<const Vec2> a, std::span<const Vec2> b) {
    if (b.size() != a.size())
        throw vtk_error("segments: " + std::to_string(a.size()) + " start points but " +
                        std::to_string(b.size()) + " end points");
    VtkPolyData data;
    data.points.reserve(2 * a.size());
    data.line_connectivity.reserve(2 * a.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
        data.line_connectivity.push_back(point_id(data.points.size()));
        data.points.push_back(a[k]);
        data.line_connectivity.push_back(point_id(data.points.size()));
        data.points.push_back(b[k]);
    }
    return data;
}

VtkPolyData polygons_polydata(std::span<const Vec2> position,
                              std::span<const std::int32_t> polygon_begin,
                              std::span<const std::int32_t> polygon_vertices) {
    VtkPolyData data;
    if (polygon_begin.empty()) {
        if (!polygon_vertices.empty())
            throw vtk_error("polygons: no polygon_begin but " +
                            std::to_string(polygon_vertices.size()) + " polygon vertices");
        return data;
    }
    if (polygon_begin.front() != 0 ||
        static_cast<std::size_t>(polygon_begin.back()) != polygon_vertices.size())
        throw vtk_error("polygons: polygon_begin runs from " +
                        std::to_string(polygon_begin.front()) + " to " +
                        std::to_string(polygon_begin.back()) + ", expected 0 to " +
                        std::to_string(polygon_vertices.size()) + " (the vertex count)");
    data.points.reserve(polygon_vertices.size());
    data.polygon_connectivity.reserve(polygon_vertices.size());
    data.polygon_offsets.reserve(polygon_begin.size() - 1);
    for (std::size_t p = 0; p + 1 < polygon_begin.size(); ++p) {
        const std::int32_t begin = polygon_begin[p];
        const std::int32_t end = polygon_begin[p + 1];
        if (end < begin + 3)
            throw vtk_error("polygons: polygon " + std::to_string(p) + " has " +
                            std::to_string(end - begin) + " vertices, expected at least 3");
        for (std::int32_t k = begin; k < end; ++k) {
            const std::int32_t v = polygon_vertices[static_cast<std::size_t>(k)];
            if (v < 0 || static_cast<std::size_t>(v) >= position.size())
                throw vtk_error("polygons: polygon " + std::to_string(p) + " vertex " +
                                std::to_string(v) + " is not a position index (" +
                                std::to_string(position.size()) + " positions)");
            data.polygon_connectivity.push_back(point_id(data.points.size()));
            data.points.push_back(position[static_cast<std::size_t>(v)]);
        }
        data.polygon_offsets.push_back(point_id(data.points.size()));
    }
    return data;
}

} // namespace hfdem
