#pragma once

#include "core/vec2.hpp"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace hfdem {

// VTK XML PolyData (.vtp) and collection (.pvd) files for ParaView. Plain data in, no
// physics: callers convert their state into a VtkPolyData (SI units, as given) and the
// writer checks it, formats it and writes it atomically.

// How a .vtp holds its numbers. binary: VTK's appended raw data, each array compressed
// with zlib in blocks (header_type UInt64, vtkZLibDataCompressor: what ParaView's own
// writer makes), a fraction of the ascii size (docs/paraview.md). ascii: the numbers as
// text, each the shortest representation that reads back to the same double, to read by
// eye or diff. Both carry the same arrays and the same bits.
enum class VtkEncoding { binary, ascii };

// One named array of per-point or per-cell values, `components` values per tuple
// (1: scalars, 3: vectors; 2D vectors carry z = 0). `integer` arrays are written as
// Int32 and must hold integral values in the Int32 range; the others as Float64.
// `component_names`, empty or one per component, are what ParaView shows for each
// component (ComponentName0, ...) instead of "0", "1", "2".
struct VtkArray {
    std::string name;
    std::vector<double> values;
    int components = 1;
    bool integer = false;
    std::vector<std::string> component_names = {};
};

VtkArray vtk_scalars(std::string name, std::span<const double> values);
// Three components per tuple: (x, y, 0), named X, Y, Z.
VtkArray vtk_vectors(std::string name, std::span<const Vec2> values);
// Tuples of component_names.size() values each, `values` tuple after tuple.
VtkArray vtk_tuples(std::string name, std::vector<double> values,
                    std::vector<std::string> component_names);
VtkArray vtk_integers(std::string name, std::span<const std::int32_t> values);

// Points (z = 0) and up to three kinds of cells. Cells are numbered in VTK order:
// vertices first, then lines, then polygons; `cell_data` follows that order.
struct VtkPolyData {
    std::vector<Vec2> points;
    // One vertex cell per point (particles).
    bool vertices = false;
    // Pairs of point ids, one line cell per pair (bonds, cracks, segments).
    std::vector<std::int32_t> line_connectivity;
    // VTK-style: polygon p has the point ids polygon_connectivity[offsets[p-1] ..
    // offsets[p]) (offsets[-1] = 0): the offsets are the ends of the polygons.
    std::vector<std::int32_t> polygon_offsets;
    std::vector<std::int32_t> polygon_connectivity;
    std::vector<VtkArray> point_data;
    std::vector<VtkArray> cell_data;

    std::size_t vertex_count() const { return vertices ? points.size() : 0; }
    std::size_t line_count() const { return line_connectivity.size() / 2; }
    std::size_t polygon_count() const { return polygon_offsets.size(); }
    std::size_t cell_count() const { return vertex_count() + line_count() + polygon_count(); }
};

// The .vtp file's bytes (text for ascii). Throws std::invalid_argument (naming the
// array, the index, the size and the expected size) on an array of the wrong size, a
// non-finite value (a run must never silently write NaN), a cell id out of range,
// malformed polygon offsets, an empty or repeated array name, component names that are
// not one per component, or a name that XML cannot carry.
std::string vtp_text(const VtkPolyData& data, VtkEncoding encoding = VtkEncoding::binary);
// vtp_text written through write_file_atomically: a killed run leaves the old file
// or the new one, never half of one.
void write_vtp(const std::filesystem::path& path, const VtkPolyData& data,
               VtkEncoding encoding = VtkEncoding::binary);

// A .pvd collection (a time series of datasets for ParaView). Every write() rewrites
// the whole file atomically, so after each add + write the .pvd on disk is valid and
// lists every dataset added so far, in the order added.
class PvdSeries {
  public:
    struct Entry {
        double time = 0.0;
        std::string file; // relative to the .pvd's directory
        int part = 0;
    };

    explicit PvdSeries(std::filesystem::path pvd_path);

    // Throws std::invalid_argument on a non-finite time, a time earlier than the last
    // entry's, a (time, part) already listed, an empty or absolute file name, or a
    // negative part.
    void add(double time, const std::string& relative_file, int part = 0);
    std::string text() const;
    void write() const;

    std::span<const Entry> entries() const { return entries_; }
    const std::filesystem::path& path() const { return path_; }

  private:
    std::filesystem::path path_;
    std::vector<Entry> entries_;
};

// Builders from the project's plain data. They copy the geometry; callers append
// further arrays (velocity, stress, ...) to point_data / cell_data.

// One vertex cell per particle; point_data "radius_m".
VtkPolyData particles_polydata(std::span<const Vec2> position, std::span<const double> radius);
// One line cell per segment a[k] -> b[k]; points 2k and 2k+1 are a[k] and b[k].
VtkPolyData segments_polydata(std::span<const Vec2> a, std::span<const Vec2> b);
// Polygon p has the vertices position[polygon_vertices[polygon_begin[p] ..
// polygon_begin[p+1])] (polygon_begin has one entry more than there are polygons, an
// empty span is no polygon). Points are copied per polygon, so every polygon is
// independent; polygons need at least three vertices.
VtkPolyData polygons_polydata(std::span<const Vec2> position,
                              std::span<const std::int32_t> polygon_begin,
                              std::span<const std::int32_t> polygon_vertices);

} // namespace hfdem
