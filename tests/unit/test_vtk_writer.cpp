// The VTK XML writer (io/vtk_writer.hpp), read back with the test-side reader
// (tests/support/vtk_reader.hpp), and the reader's own strictness.
#include "../support/vtk_reader.hpp"
#include "io/vtk_writer.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <gtest/gtest.h>
#include <limits>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <vector>
#include <zlib.h>

namespace fs = std::filesystem;
using namespace hfdem;
using test::VtkFileSummary;
using test::VtkReadError;

namespace {

fs::path scratch(const std::string& name) {
    const fs::path dir =
        fs::temp_directory_path() / ("hfdem-vtk-" + std::to_string(::getpid()) + "-" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

// The message of the std::invalid_argument `f` throws ("" when it throws nothing).
template <class F> std::string invalid_argument_message(F f) {
    try {
        f();
    } catch (const std::invalid_argument& e) {
        return e.what();
    }
    return "";
}

template <class F> std::string read_error_message(F f) {
    try {
        f();
    } catch (const VtkReadError& e) {
        return e.what();
    }
    return "";
}

std::vector<double> xyz(std::initializer_list<Vec2> points) {
    std::vector<double> out;
    for (const Vec2 p : points) {
        out.push_back(p.x);
        out.push_back(p.y);
        out.push_back(0.0);
    }
    return out;
}

using Ids = std::vector<std::int64_t>;

constexpr VtkEncoding both_encodings[] = {VtkEncoding::binary, VtkEncoding::ascii};

const char* encoding_name(VtkEncoding encoding) {
    return encoding == VtkEncoding::binary ? "binary" : "ascii";
}

// No file of the atomic writer's temporaries (NAME.tmp.PID.N) left in `dir`.
bool temporary_left(const fs::path& dir) {
    for (const auto& entry : fs::directory_iterator(dir))
        if (entry.path().filename().string().find(".tmp.") != std::string::npos)
            return true;
    return false;
}

} // namespace

TEST(VtkWriter, TwoParticlesRoundTripAsVertexCellsWithTheirArrays) {
    for (const VtkEncoding encoding : both_encodings) {
        SCOPED_TRACE(encoding_name(encoding));
        const fs::path dir = scratch(std::string("particles-") + encoding_name(encoding));
        const std::vector<Vec2> position{{0.1, -1.0 / 3.0}, {2.5e-3, 7.0}};
        const std::vector<double> radius{1.0e-3, 0.7e-3};
        const std::vector<Vec2> velocity{{1.5, -2.0}, {0.0, 3.25}};
        const std::vector<std::int32_t> id{0, -7};

        VtkPolyData data = particles_polydata(position, radius);
        data.point_data.push_back(vtk_vectors("velocity_m_s", velocity));
        data.point_data.push_back(vtk_integers("id", id));
        data.cell_data.push_back(vtk_scalars("cell_mass_kg", std::vector<double>{2.0, 3.0}));
        write_vtp(dir / "particles.vtp", data, encoding);
        EXPECT_FALSE(temporary_left(dir));

        const VtkFileSummary s = test::read_vtp(dir / "particles.vtp");
        EXPECT_EQ(s.number_of_points, 2u);
        EXPECT_EQ(s.number_of_verts, 2u);
        EXPECT_EQ(s.number_of_lines, 0u);
        EXPECT_EQ(s.number_of_strips, 0u);
        EXPECT_EQ(s.number_of_polys, 0u);
        EXPECT_EQ(s.verts.connectivity, (Ids{0, 1}));
        EXPECT_EQ(s.verts.offsets, (Ids{1, 2}));
        EXPECT_EQ(s.points.type, "Float64");
        EXPECT_EQ(s.points.values, xyz({position[0], position[1]}));

        ASSERT_EQ(s.point_data.size(), 3u);
        const auto& r = s.point_array("radius_m");
        EXPECT_EQ(r.type, "Float64");
        EXPECT_EQ(r.components, 1);
        EXPECT_EQ(r.values, radius);
        EXPECT_TRUE(r.component_names.empty());
        const auto& v = s.point_array("velocity_m_s");
        EXPECT_EQ(v.components, 3);
        EXPECT_EQ(v.values.size(), 2u * 3u);
        EXPECT_EQ(v.values, xyz({velocity[0], velocity[1]}));
        EXPECT_EQ(v.component_names, (std::vector<std::string>{"x", "y", "z"}));
        const auto& i = s.point_array("id");
        EXPECT_EQ(i.type, "Int32");
        EXPECT_EQ(i.values, (std::vector<double>{0.0, -7.0}));
        EXPECT_EQ(s.cell_array("cell_mass_kg").values, (std::vector<double>{2.0, 3.0}));
        EXPECT_EQ(s.points.format, encoding == VtkEncoding::binary ? "appended" : "ascii");
    }
}

// ParaView's legend shows ComponentName0.. instead of "0 1 2" (and "Magnitude").
TEST(VtkWriter, TensorComponentsCarryTheirNames) {
    VtkPolyData data = particles_polydata(std::vector<Vec2>{{0, 0}}, std::vector<double>{1.0});
    data.point_data.push_back(vtk_tuples("stress_pa", {1.0, 2.0, -3.0}, {"xx", "yy", "xy"}));
    for (const VtkEncoding encoding : both_encodings) {
        const VtkFileSummary s = test::parse_vtp(vtp_text(data, encoding));
        const auto& t = s.point_array("stress_pa");
        EXPECT_EQ(t.components, 3);
        EXPECT_EQ(t.component_names, (std::vector<std::string>{"xx", "yy", "xy"}));
        EXPECT_EQ(t.values, (std::vector<double>{1.0, 2.0, -3.0}));
    }
    data.point_data.back().component_names.pop_back();
    EXPECT_NE(invalid_argument_message([&] {
                  vtp_text(data);
              }).find("'stress_pa' has 2 component names, expected none or 3"),
              std::string::npos);
    data.point_data.back().component_names = {"xx", "", "xy"};
    EXPECT_NE(invalid_argument_message([&] { vtp_text(data); }).find("empty component name"),
              std::string::npos);
}

// The binary layout of VTK's documentation, checked by hand on one small array: the
// header [#blocks][block size][last partial block][compressed sizes] (UInt64) at the
// array's offset into the appended data, then the zlib stream of its bytes.
TEST(VtkWriter, BinaryIsZlibCompressedAppendedDataWithVtksBlockHeader) {
    const std::vector<double> radius{1.0e-3, 0.7e-3};
    const std::string text =
        vtp_text(particles_polydata(std::vector<Vec2>{{0, 0}, {1, 0}}, radius));
    EXPECT_NE(text.find("<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
                        "header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\">"),
              std::string::npos);
    EXPECT_NE(text.find("<DataArray type=\"Float64\" Name=\"radius_m\" NumberOfComponents=\"1\" "
                        "format=\"appended\" offset=\"0\"/>"),
              std::string::npos);
    EXPECT_NE(text.find("<DataArray type=\"Int64\" Name=\"connectivity\" format=\"appended\" "
                        "offset=\""),
              std::string::npos);
    const std::string opening = "<AppendedData encoding=\"raw\">\n   _";
    const std::size_t data = text.find(opening);
    ASSERT_NE(data, std::string::npos);
    EXPECT_TRUE(text.ends_with("\n  </AppendedData>\n</VTKFile>\n"));
    const std::string_view raw = std::string_view(text).substr(data + opening.size());
    const auto word = [&](std::size_t k) {
        std::uint64_t v = 0;
        for (std::size_t b = 0; b < 8; ++b)
            v |= static_cast<std::uint64_t>(static_cast<unsigned char>(raw[8 * k + b])) << (8 * b);
        return v;
    };
    EXPECT_EQ(word(0), 1u);     // one block
    EXPECT_EQ(word(1), 32768u); // VTK's block size
    EXPECT_EQ(word(2), 16u);    // the last (only) block is partial: two doubles
    const std::uint64_t compressed = word(3);
    std::string bytes(16, '\0');
    uLongf size = 16;
    ASSERT_EQ(uncompress(reinterpret_cast<Bytef*>(bytes.data()), &size,
                         reinterpret_cast<const Bytef*>(raw.data() + 32), compressed),
              Z_OK);
    ASSERT_EQ(size, 16u);
    std::uint64_t first = 0;
    for (std::size_t b = 0; b < 8; ++b)
        first |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[b])) << (8 * b);
    EXPECT_EQ(std::bit_cast<double>(first), radius[0]); // little-endian Float64
}

// Arrays of several blocks: a full last block has the partial size 0; a partial one
// its size; an empty array no block (VTK writes the header (0, 32768, 0)).
TEST(VtkWriter, BinaryArraysOfManyBlocksRoundTrip) {
    for (const std::size_t n :
         {std::size_t{0}, std::size_t{4096}, std::size_t{5000}, std::size_t{3 * 4096 + 1}}) {
        std::vector<Vec2> position;
        std::vector<double> radius;
        for (std::size_t k = 0; k < n; ++k) {
            position.push_back({1.0e-3 * static_cast<double>(k), std::sin(static_cast<double>(k))});
            radius.push_back(1.0 / static_cast<double>(k + 1));
        }
        const VtkFileSummary s = test::parse_vtp(vtp_text(particles_polydata(position, radius)));
        EXPECT_EQ(s.point_array("radius_m").values, radius) << n;
        EXPECT_EQ(s.number_of_verts, n);
        EXPECT_EQ(s.verts.offsets.size(), n);
        if (n > 0) {
            EXPECT_EQ(s.verts.offsets.back(), static_cast<std::int64_t>(n));
            EXPECT_EQ(s.points.values[3 * (n - 1) + 1], position.back().y);
        }
    }
}

TEST(VtkWriter, OneSegmentRoundTripsAsOneLineCell) {
    const fs::path dir = scratch("segment");
    const std::vector<Vec2> a{{-1.0e-3, 2.0e-3}};
    const std::vector<Vec2> b{{4.0e-3, 0.125}};
    VtkPolyData data = segments_polydata(a, b);
    data.cell_data.push_back(vtk_scalars("aperture_m", std::vector<double>{3.0e-6}));
    write_vtp(dir / "segment.vtp", data);

    const VtkFileSummary s = test::read_vtp(dir / "segment.vtp");
    EXPECT_EQ(s.number_of_points, 2u);
    EXPECT_EQ(s.number_of_verts, 0u);
    EXPECT_EQ(s.number_of_lines, 1u);
    EXPECT_EQ(s.number_of_polys, 0u);
    EXPECT_EQ(s.lines.cell(0), (Ids{0, 1}));
    EXPECT_EQ(s.lines.offsets, (Ids{2}));
    EXPECT_EQ(s.points.values, xyz({a[0], b[0]}));
    EXPECT_TRUE(s.point_data.empty());
    ASSERT_EQ(s.cell_data.size(), 1u);
    EXPECT_EQ(s.cell_data[0].name, "aperture_m");
    EXPECT_EQ(s.cell_data[0].values, (std::vector<double>{3.0e-6}));
}

TEST(VtkWriter, TriangleAndSquareRoundTripAsIndependentPolygons) {
    const fs::path dir = scratch("polygons");
    // Square 0-1-2-3 and a triangle 1-4-2 on its right side, sharing the edge 1-2.
    const std::vector<Vec2> position{{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}, {0.0, 1.0}, {1.5, 0.5}};
    const std::vector<std::int32_t> begin{0, 3, 7};
    const std::vector<std::int32_t> vertices{1, 4, 2, 0, 1, 2, 3};
    VtkPolyData data = polygons_polydata(position, begin, vertices);
    data.cell_data.push_back(vtk_scalars("pressure_pa", std::vector<double>{1.0e6, 2.5e5}));
    data.cell_data.push_back(vtk_integers("domain", std::vector<std::int32_t>{4, 9}));
    write_vtp(dir / "polygons.vtp", data);

    const VtkFileSummary s = test::read_vtp(dir / "polygons.vtp");
    // Points are copied per polygon: 3 + 4.
    EXPECT_EQ(s.number_of_points, 7u);
    EXPECT_EQ(s.number_of_verts, 0u);
    EXPECT_EQ(s.number_of_lines, 0u);
    EXPECT_EQ(s.number_of_polys, 2u);
    EXPECT_EQ(s.polys.cell(0), (Ids{0, 1, 2}));
    EXPECT_EQ(s.polys.cell(1), (Ids{3, 4, 5, 6}));
    EXPECT_EQ(s.points.values, xyz({position[1], position[4], position[2], position[0], position[1],
                                    position[2], position[3]}));
    EXPECT_EQ(s.cell_array("pressure_pa").values, (std::vector<double>{1.0e6, 2.5e5}));
    EXPECT_EQ(s.cell_array("domain").type, "Int32");
    EXPECT_EQ(s.cell_array("domain").values, (std::vector<double>{4.0, 9.0}));
}

TEST(VtkWriter, CellDataFollowsVtkOrderVertsThenLinesThenPolys) {
    VtkPolyData data;
    data.points = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    data.vertices = true;            // cells 0..3
    data.line_connectivity = {0, 2}; // cell 4
    data.polygon_offsets = {4};      // cell 5
    data.polygon_connectivity = {0, 1, 2, 3};
    data.cell_data.push_back(vtk_scalars("c", std::vector<double>{0, 1, 2, 3, 4, 5}));
    EXPECT_EQ(data.cell_count(), 6u);
    const VtkFileSummary s = test::parse_vtp(vtp_text(data));
    EXPECT_EQ(s.number_of_cells(), 6u);
    EXPECT_EQ(s.lines.cell(0), (Ids{0, 2}));
    EXPECT_EQ(s.polys.cell(0), (Ids{0, 1, 2, 3}));
    EXPECT_EQ(s.cell_array("c").values, (std::vector<double>{0, 1, 2, 3, 4, 5}));
}

TEST(VtkWriter, NumbersRoundTripBitForBit) {
    const std::vector<double> values{0.1,
                                     1.0 / 3.0,
                                     std::nextafter(1.0, 2.0),
                                     std::numeric_limits<double>::min(),
                                     std::numeric_limits<double>::denorm_min(),
                                     std::numeric_limits<double>::max(),
                                     -std::numeric_limits<double>::max(),
                                     -0.0,
                                     1.0e21,
                                     123456789012345678.0,
                                     -2.5e-7};
    std::vector<Vec2> position;
    for (std::size_t k = 0; k < values.size(); ++k)
        position.push_back({values[k], values[values.size() - 1 - k]});
    for (const VtkEncoding encoding : both_encodings) {
        SCOPED_TRACE(encoding_name(encoding));
        const VtkFileSummary s =
            test::parse_vtp(vtp_text(particles_polydata(position, values), encoding));
        const auto& r = s.point_array("radius_m").values;
        ASSERT_EQ(r.size(), values.size());
        for (std::size_t k = 0; k < values.size(); ++k) {
            EXPECT_EQ(r[k], values[k]) << k;
            EXPECT_EQ(std::signbit(r[k]), std::signbit(values[k])) << k;
            EXPECT_EQ(s.points.values[3 * k], position[k].x) << k;
            EXPECT_EQ(s.points.values[3 * k + 1], position[k].y) << k;
        }
    }
}

TEST(VtkWriter, TextHasTheVtkPolyDataLayout) {
    const std::vector<Vec2> a{{0, 0}};
    const std::vector<Vec2> b{{1, 0}};
    const std::string text = vtp_text(segments_polydata(a, b), VtkEncoding::ascii);
    EXPECT_EQ(text.rfind("<?xml version=\"1.0\"?>\n", 0), 0u);
    EXPECT_NE(text.find("<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
                        "header_type=\"UInt64\">"),
              std::string::npos);
    EXPECT_NE(text.find("<Piece NumberOfPoints=\"2\" NumberOfVerts=\"0\" NumberOfLines=\"1\" "
                        "NumberOfStrips=\"0\" NumberOfPolys=\"0\">"),
              std::string::npos);
    EXPECT_NE(text.find("<DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" "
                        "format=\"ascii\">"),
              std::string::npos);
    EXPECT_NE(text.find("<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">"),
              std::string::npos);
    EXPECT_NE(text.find("<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">"),
              std::string::npos);
    const test::XmlElement root = test::parse_xml(text);
    const auto& piece = root.children.at(0).children.at(0);
    ASSERT_EQ(piece.children.size(), 7u);
    const std::vector<std::string> order{"PointData", "CellData", "Points", "Verts",
                                         "Lines",     "Strips",   "Polys"};
    for (std::size_t k = 0; k < order.size(); ++k)
        EXPECT_EQ(piece.children[k].name, order[k]);
}

TEST(VtkWriter, EmptyPolyDataIsAValidFile) {
    for (const VtkEncoding encoding : both_encodings) {
        const VtkFileSummary s = test::parse_vtp(vtp_text(VtkPolyData{}, encoding));
        EXPECT_EQ(s.number_of_points, 0u);
        EXPECT_EQ(s.number_of_cells(), 0u);
        const VtkFileSummary p = test::parse_vtp(vtp_text(particles_polydata({}, {}), encoding));
        EXPECT_EQ(p.number_of_verts, 0u);
        EXPECT_EQ(p.point_array("radius_m").values.size(), 0u);
    }
}

TEST(VtkWriter, RejectsArraysOfTheWrongSizeNamingThem) {
    const std::vector<Vec2> position{{0, 0}, {1, 0}};
    VtkPolyData data = particles_polydata(position, std::vector<double>{1, 1});
    data.point_data.push_back(vtk_scalars("stress_pa", std::vector<double>{1, 2, 3}));
    std::string m = invalid_argument_message([&] { vtp_text(data); });
    EXPECT_NE(m.find("'stress_pa'"), std::string::npos) << m;
    EXPECT_NE(m.find("has 3 values, expected 2"), std::string::npos) << m;

    data.point_data.back() = vtk_vectors("velocity_m_s", std::vector<Vec2>{{1, 2}});
    m = invalid_argument_message([&] { vtp_text(data); });
    EXPECT_NE(m.find("'velocity_m_s' has 3 values, expected 6"), std::string::npos) << m;

    data.point_data.pop_back();
    data.cell_data.push_back(vtk_scalars("aperture_m", std::vector<double>{1, 2, 3}));
    m = invalid_argument_message([&] { vtp_text(data); });
    EXPECT_NE(m.find("cell array 'aperture_m' has 3 values, expected 2"), std::string::npos) << m;

    const fs::path dir = scratch("size-mismatch");
    EXPECT_THROW(write_vtp(dir / "bad.vtp", data), std::invalid_argument);
    EXPECT_TRUE(fs::is_empty(dir)) << "nothing written, not even a temporary";
}

TEST(VtkWriter, RejectsNonFiniteValuesNamingTheArrayAndIndex) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    const std::vector<Vec2> position{{0, 0}, {1, 0}};

    std::string m = invalid_argument_message([&] {
        vtp_text(particles_polydata(position, std::vector<double>{1.0, nan}));
    });
    EXPECT_NE(m.find("'radius_m' value 1"), std::string::npos) << m;
    EXPECT_NE(m.find("not finite"), std::string::npos) << m;

    VtkPolyData data = particles_polydata(position, std::vector<double>{1, 1});
    data.point_data.push_back(vtk_vectors("velocity_m_s", std::vector<Vec2>{{0, 0}, {inf, 0}}));
    m = invalid_argument_message([&] { vtp_text(data); });
    EXPECT_NE(m.find("'velocity_m_s' value 3 (tuple 1, component 0)"), std::string::npos) << m;

    data.point_data.pop_back();
    data.cell_data.push_back(vtk_scalars("energy_j", std::vector<double>{-inf, 0}));
    m = invalid_argument_message([&] { vtp_text(data); });
    EXPECT_NE(m.find("'energy_j' value 0"), std::string::npos) << m;

    m = invalid_argument_message([&] {
        vtp_text(particles_polydata(std::vector<Vec2>{{0, nan}}, std::vector<double>{1}));
    });
    EXPECT_NE(m.find("point 0"), std::string::npos) << m;

    const fs::path dir = scratch("nan");
    EXPECT_THROW(write_vtp(dir / "bad.vtp", data), std::invalid_argument);
    EXPECT_TRUE(fs::is_empty(dir));
}

TEST(VtkWriter, RejectsMalformedCellsAndArrays) {
    const auto rejects = [](const VtkPolyData& d, const std::string& expected) {
        const std::string m = invalid_argument_message([&] { vtp_text(d); });
        EXPECT_NE(m.find(expected), std::string::npos) << "message: '" << m << "'";
    };
    VtkPolyData base;
    base.points = {{0, 0}, {1, 0}, {1, 1}};

    VtkPolyData d = base;
    d.line_connectivity = {0, 3};
    rejects(d, "line_connectivity entry 1 = 3 is not a point id");
    d.line_connectivity = {0, 1, 2};
    rejects(d, "expected pairs");
    d = base;
    d.polygon_offsets = {2};
    d.polygon_connectivity = {0, 1};
    rejects(d, "at least 3 vertices");
    d.polygon_offsets = {3};
    d.polygon_connectivity = {0, 1, 2, 0};
    rejects(d, "polygon_offsets end at 3 but polygon_connectivity has 4");
    d = base;
    d.point_data = {vtk_scalars("a", std::vector<double>{1, 2, 3}),
                    vtk_scalars("a", std::vector<double>{1, 2, 3})};
    rejects(d, "'a' appears twice");
    d.point_data = {vtk_scalars("", std::vector<double>{1, 2, 3})};
    rejects(d, "empty name");
    d.point_data = {VtkArray{"flag", {0, 1.5, 2}, 1, true, {}}};
    rejects(d, "'flag' value 1 = 1.5 is not an Int32");
    d.point_data = {VtkArray{"big", {0, 1, 4294967296.0}, 1, true, {}}};
    rejects(d, "'big' value 2");
    d.point_data = {VtkArray{"none", {}, 0, false, {}}};
    rejects(d, "'none' has 0 components");
}

TEST(VtkWriter, BuildersRejectInconsistentInput) {
    const std::vector<Vec2> two{{0, 0}, {1, 0}};
    const std::vector<Vec2> one{{0, 0}};
    EXPECT_NE(invalid_argument_message([&] {
                  particles_polydata(two, std::vector<double>{1});
              }).find("radius has 1 values, expected 2"),
              std::string::npos);
    EXPECT_NE(invalid_argument_message([&] {
                  segments_polydata(two, one);
              }).find("2 start points but 1 end points"),
              std::string::npos);
    const std::vector<Vec2> square{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    EXPECT_NE(invalid_argument_message([&] {
                  polygons_polydata(square, std::vector<std::int32_t>{0, 3},
                                    std::vector<std::int32_t>{0, 1, 4});
              }).find("vertex 4 is not a position index"),
              std::string::npos);
    EXPECT_NE(invalid_argument_message([&] {
                  polygons_polydata(square, std::vector<std::int32_t>{0, 2},
                                    std::vector<std::int32_t>{0, 1});
              }).find("polygon 0 has 2 vertices"),
              std::string::npos);
    EXPECT_NE(invalid_argument_message([&] {
                  polygons_polydata(square, std::vector<std::int32_t>{0, 3},
                                    std::vector<std::int32_t>{0, 1, 2, 3});
              }).find("expected 0 to 4"),
              std::string::npos);
    EXPECT_EQ(polygons_polydata(square, {}, {}).polygon_count(), 0u);
}

TEST(VtkWriter, EscapesXmlSpecialCharactersInNames) {
    const std::string name = "a<b>&\"c\" 'd'\tσ_xx";
    VtkPolyData data = particles_polydata(std::vector<Vec2>{{0, 0}}, std::vector<double>{1});
    data.point_data.push_back(vtk_scalars(name, std::vector<double>{2}));
    const std::string text = vtp_text(data, VtkEncoding::ascii);
    EXPECT_EQ(text.find("a<b>"), std::string::npos);
    EXPECT_NE(text.find("a&lt;b&gt;&amp;&quot;c&quot; &apos;d&apos;&#9;σ_xx"), std::string::npos);
    const VtkFileSummary s = test::parse_vtp(text);
    EXPECT_EQ(s.point_array(name).values, (std::vector<double>{2}));

    data.point_data.back().name = "bell\x07";
    EXPECT_NE(invalid_argument_message([&] { vtp_text(data); }).find("control character 7"),
              std::string::npos);
    data.point_data.back().name = "latin1 \xE9t\xE9";
    EXPECT_NE(invalid_argument_message([&] { vtp_text(data); }).find("not valid UTF-8"),
              std::string::npos);
}

TEST(VtkPvdSeries, ListsEntriesInOrderAndStaysValidAfterEachWrite) {
    const fs::path dir = scratch("series");
    PvdSeries series(dir / "particles.pvd");
    const std::vector<double> times{0.0, 1.0e-7, 2.5e-7};
    for (std::size_t k = 0; k < times.size(); ++k) {
        const std::string file = "particles_" + std::to_string(k) + ".vtp";
        write_vtp(dir / file,
                  particles_polydata(std::vector<Vec2>{{double(k), 0}}, std::vector<double>{1}));
        series.add(times[k], file);
        series.write();
        EXPECT_FALSE(temporary_left(dir));

        const auto entries = test::read_pvd(dir / "particles.pvd");
        ASSERT_EQ(entries.size(), k + 1);
        for (std::size_t j = 0; j <= k; ++j) {
            EXPECT_EQ(entries[j].timestep, times[j]);
            EXPECT_EQ(entries[j].file, "particles_" + std::to_string(j) + ".vtp");
            EXPECT_EQ(entries[j].part, 0);
            EXPECT_EQ(entries[j].group, "");
        }
        const auto datasets = test::read_pvd_datasets(dir / "particles.pvd");
        ASSERT_EQ(datasets.size(), k + 1);
        EXPECT_EQ(datasets[k].points.values[0], double(k));
    }
    ASSERT_EQ(series.entries().size(), 3u);
    EXPECT_EQ(series.entries()[2].time, 2.5e-7);
    EXPECT_EQ(series.entries()[2].file, "particles_2.vtp");
    EXPECT_EQ(series.path(), dir / "particles.pvd");

    const std::string text = series.text();
    EXPECT_NE(text.find("<VTKFile type=\"Collection\" version=\"1.0\" "
                        "byte_order=\"LittleEndian\">"),
              std::string::npos);
    EXPECT_NE(text.find("<DataSet timestep=\"1e-07\" group=\"\" part=\"0\" "
                        "file=\"particles_1.vtp\"/>"),
              std::string::npos);
}

TEST(VtkPvdSeries, AnEmptySeriesIsAValidCollection) {
    const PvdSeries series("unused.pvd");
    EXPECT_TRUE(test::parse_pvd(series.text()).empty());
}

TEST(VtkPvdSeries, RejectsEntriesThatWouldMakeAConfusingSeries) {
    PvdSeries series("unused.pvd");
    series.add(1.0, "a.vtp");
    series.add(1.0, "b.vtp", 1); // another part at the same time
    const auto message = [&](double t, const std::string& f, int part) {
        return invalid_argument_message([&] { series.add(t, f, part); });
    };
    EXPECT_NE(message(std::nan(""), "c.vtp", 0).find("non-finite time"), std::string::npos);
    EXPECT_NE(message(0.5, "c.vtp", 0).find("earlier than the last entry's time 1"),
              std::string::npos);
    EXPECT_NE(message(1.0, "c.vtp", 1).find("already listed ('b.vtp')"), std::string::npos);
    EXPECT_NE(message(2.0, "", 0).find("empty file name"), std::string::npos);
    EXPECT_NE(message(2.0, "/tmp/c.vtp", 0).find("is absolute"), std::string::npos);
    EXPECT_NE(message(2.0, "c.vtp", -1).find("part -1"), std::string::npos);
    EXPECT_NE(message(2.0, "c\x01.vtp", 0).find("control character"), std::string::npos);
    EXPECT_EQ(series.entries().size(), 2u) << "a rejected entry is not added";
    EXPECT_EQ(test::parse_pvd(series.text()).size(), 2u);
}

TEST(VtkPvdSeries, EscapesFileNames) {
    PvdSeries series("unused.pvd");
    series.add(0.0, "run \"1\" & <2>/state 'a'.vtp");
    const auto entries = test::parse_pvd(series.text());
    ASSERT_EQ(entries.size(), 1u);
    EXPECT_EQ(entries[0].file, "run \"1\" & <2>/state 'a'.vtp");
}

TEST(VtkReader, RejectsMalformedXml) {
    const auto rejects = [](const std::string& text, const std::string& expected) {
        const std::string m = read_error_message([&] { test::parse_xml(text); });
        EXPECT_NE(m.find(expected), std::string::npos)
            << "text: " << text << "\nmessage: '" << m << "'";
    };
    rejects("<a><b></a></b>", "</a> closes <b>");
    rejects("<a><b>", "end of document inside <b>");
    rejects("<a x=1/>", "quoted attribute value");
    rejects("<a x=\"1\" x=\"2\"/>", "attribute x repeated");
    rejects("<a>&nbsp;</a>", "unknown entity");
    rejects("<a>R&D</a>", "entity");
    rejects("<a/><b/>", "content after the root element");
    rejects("<a x=\"<\"/>", "'<' inside an attribute value");
    rejects("", "expected the root element");
    rejects("<a><!-- x -- y --></a>", "'--' inside a comment");
    rejects("<a>&#0;</a>", "not an XML character");

    const test::XmlElement e =
        test::parse_xml("<?xml version=\"1.0\"?>\n<!-- c --><a k='v &amp; &#x3C3;'>t<![CDATA[<x>]]>"
                        "<b/>&lt;</a>\n");
    EXPECT_EQ(e.name, "a");
    EXPECT_EQ(e.attribute("k"), "v & σ");
    EXPECT_EQ(e.text, "t<x><");
    ASSERT_EQ(e.children.size(), 1u);
    EXPECT_EQ(e.children[0].name, "b");
    EXPECT_EQ(e.children[0].line, 2u);
}

TEST(VtkReader, RejectsVtpFilesThatDisagreeWithThemselves) {
    VtkPolyData data = segments_polydata(std::vector<Vec2>{{0, 0}}, std::vector<Vec2>{{1, 0}});
    data.point_data.push_back(vtk_scalars("p", std::vector<double>{1, 2}));
    const std::string good = vtp_text(data, VtkEncoding::ascii);
    ASSERT_NO_THROW(test::parse_vtp(good));
    const auto edited = [&](const std::string& from, const std::string& to) {
        std::string text = good;
        const std::size_t at = text.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        return text.replace(at, from.size(), to);
    };
    const auto rejects = [](const std::string& text, const std::string& expected) {
        const std::string m = read_error_message([&] { test::parse_vtp(text); });
        EXPECT_NE(m.find(expected), std::string::npos) << "message: '" << m << "'";
    };
    rejects(edited("NumberOfPoints=\"2\"", "NumberOfPoints=\"3\""), "expected NumberOfPoints = 3");
    rejects(edited("NumberOfLines=\"1\"", "NumberOfLines=\"2\""), "expected NumberOfLines = 2");
    rejects(edited("          1 2\n", "          1 2 3\n"), "'p' has 3 tuples");
    rejects(edited("          1 2\n", "          1 nan\n"), "is not finite");
    rejects(edited("          0 1\n", "          0 2\n"), "connectivity entry 1 = 2");
    rejects(edited("format=\"ascii\"", "format=\"binary\""), "only ascii and appended");
    rejects(edited("type=\"PolyData\"", "type=\"UnstructuredGrid\""), "expected \"PolyData\"");
    rejects(edited("</Piece>", "</Peace>"), "</Peace> closes <Piece>");
}

TEST(VtkReader, RejectsAppendedDataThatDoesNotDecode) {
    VtkPolyData data =
        particles_polydata(std::vector<Vec2>{{0, 0}, {1, 0}}, std::vector<double>{1, 2});
    const std::string good = vtp_text(data);
    ASSERT_NO_THROW(test::parse_vtp(good));
    const auto rejects = [](const std::string& text, const std::string& expected) {
        const std::string m = read_error_message([&] { test::parse_vtp(text); });
        EXPECT_NE(m.find(expected), std::string::npos) << "message: '" << m << "'";
    };
    const std::size_t data_start = good.find('_', good.find("<AppendedData")) + 1;
    std::string corrupt = good;
    corrupt[data_start + 32 + 2] ^= 0x55; // inside the first zlib stream
    rejects(corrupt, "does not inflate");
    std::string cut = good;
    cut.erase(data_start + 8, good.rfind("</AppendedData>") - data_start - 8);
    rejects(cut, "end inside its header");
    std::string moved = good;
    moved.replace(moved.find("offset=\"0\""), 10, "offset=\"9999\"");
    rejects(moved, "end inside its header");
    std::string other = good;
    other.replace(other.find("vtkZLibDataCompressor"), 21, "vtkLZ4DataCompressor");
    rejects(other, "only vtkZLibDataCompressor");
}
