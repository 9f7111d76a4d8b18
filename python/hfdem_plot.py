#!/usr/bin/env python3
"""The figures of a finished hfdem run, as PNG (PDF, SVG) files in RUN_DIR/figures/.

Reads only the run's own output files (summary.json, timeseries.csv, cracks.csv,
particles.csv, snapshots.pvd with snapshots/*.vtp, stress_map_*.csv) and writes, in
each format of --format (default png; e.g. --format pdf,png),

    fracture.png                    cracks over the specimen (a)
    crack_position_vs_time.png      crack distance along the fracture against time (b)
    borehole_pressure.png           borehole pressure, initiation and breakdown (c)
    domains_before_initiation.png   fluid domains around the borehole (d)
    stress_maps.png                 maximum principal stress maps (e)
    particle_size_distribution.png  cumulative particle-size curves (f)

for a hydraulic fracturing run, and for a platen test (summary.json scenario "ucs" or
"brazilian": no borehole, no injection) fracture.png, particle_size_distribution.png and

    stress_strain.png               stress against strain, the peak, the elastic fit
    cracks_vs_strain.png            cumulative cracks and crack energy against strain

--no-titles leaves the titles off (for a paper, whose captions say it); the axis
labels, legends and the stress maps' panel labels stay.

A figure whose input files are absent (a run without particles.csv has no crack map)
is skipped with one line on stderr; a figure of another scenario is not tried. A
malformed input file is an error: the message names the file (and the column), the
other figures are still made, and the exit code is 1.
Every message goes to stderr; stdout stays free for the caller. docs/figures.md
describes the figures. Needs Python 3, numpy and matplotlib (Debian: python3-numpy,
python3-matplotlib; scripts/install-dependencies.sh installs them).

Exit codes: 0 done (figures skipped for want of inputs included), 1 a malformed input
or a figure that failed, 2 bad command line or RUN_DIR not a directory, 3 numpy or
matplotlib missing.
"""

import argparse
import csv
import json
import math
import os
import sys
import xml.etree.ElementTree as ElementTree
import zlib

EXIT_OK = 0
EXIT_BAD_INPUT = 1
EXIT_USAGE = 2
EXIT_MISSING_MODULE = 3

FIGURES_DIRECTORY = "figures"
DPI = 150
# The file formats of the figures (hfdem's plot_formats, src/io/plot_runner.hpp).
FORMATS = ("png", "pdf", "svg")
DEFAULT_FORMAT = "png"
# No creation date in a PDF or SVG: the same run gives the same files.
UNDATED = {"pdf": {"CreationDate": None}, "svg": {"Date": None}}

# Colours and markers of the two crack modes: told apart by both.
TENSILE_STYLE = {"color": "tab:red", "marker": "o", "label": "tensile"}
SHEAR_STYLE = {"color": "tab:blue", "marker": "^", "label": "shear"}
# Marker area (pt^2) of the most energetic crack, and the floor that keeps a crack of
# (nearly) zero energy visible.
MAX_MARKER_AREA = 160.0
MIN_MARKER_AREA = 6.0
# The domains figure shows the borehole centre +- this many borehole radii.
DOMAIN_VIEW_BOREHOLE_RADII = 4.0
# Particles are SI (m) in the snapshots and mm in the CSV tables.
MM_PER_M = 1.0e3
MPA_PER_PA = 1.0e-6


class InputError(Exception):
    """A malformed input file; the message names the file and, where known, the column."""


class MissingInput(Exception):
    """A figure's input is absent; the figure is skipped (not an error)."""


def say(quiet, text):
    if not quiet:
        print("hfdem plot: " + text, file=sys.stderr)


# ---------------------------------------------------------------------------------------
# Reading the run's files


class Table:
    """A CSV table with a header: columns by name, numbers parsed on request."""

    def __init__(self, path, header, rows):
        self.path = path
        self.name = os.path.basename(path)
        self.header = header
        self.rows = rows

    def __len__(self):
        return len(self.rows)

    def has(self, column):
        return column in self.header

    def require(self, *columns):
        missing = [c for c in columns if c not in self.header]
        if missing:
            raise InputError(
                "{}: no column '{}' in the header ({})".format(
                    self.name, missing[0], ",".join(self.header)
                )
            )

    def _index(self, column):
        self.require(column)
        return self.header.index(column)

    def text(self, column):
        k = self._index(column)
        return [row[k] for row in self.rows]

    def numbers(self, column, allow_empty=False):
        """The column as floats; an empty field is NaN where allow_empty, else an error."""
        k = self._index(column)
        values = []
        for line, row in enumerate(self.rows, start=2):
            field = row[k].strip()
            if field == "" and allow_empty:
                values.append(float("nan"))
                continue
            try:
                value = float(field)
            except ValueError:
                raise InputError(
                    "{} line {}: column '{}': '{}' is not a number".format(
                        self.name, line, column, field
                    )
                ) from None
            if not math.isfinite(value):
                raise InputError(
                    "{} line {}: column '{}': '{}' is not a finite number".format(
                        self.name, line, column, field
                    )
                )
            values.append(value)
        return np.array(values, dtype=float)


def read_table(path):
    """The CSV file at path as a Table; MissingInput when it does not exist."""
    if not os.path.isfile(path):
        raise MissingInput(os.path.basename(path))
    name = os.path.basename(path)
    try:
        with open(path, newline="", encoding="utf-8") as f:
            lines = list(csv.reader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise InputError("{}: cannot be read: {}".format(name, e)) from None
    if not lines or not any(field.strip() for field in lines[0]):
        raise InputError("{}: empty file, expected a header line".format(name))
    header = [field.strip() for field in lines[0]]
    rows = []
    for line, row in enumerate(lines[1:], start=2):
        if not row:
            continue  # a blank line
        if len(row) != len(header):
            raise InputError(
                "{} line {}: {} fields, expected {} (the header's columns)".format(
                    name, line, len(row), len(header)
                )
            )
        rows.append(row)
    return Table(path, header, rows)


def read_summary(run_dir):
    """summary.json as a dict; {} when absent (figures then go without its values)."""
    path = os.path.join(run_dir, "summary.json")
    if not os.path.isfile(path):
        return {}
    try:
        with open(path, encoding="utf-8") as f:
            summary = json.load(f)
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise InputError("summary.json: not valid JSON: {}".format(e)) from None
    if not isinstance(summary, dict):
        raise InputError("summary.json: expected a JSON object at the top level")
    return summary


def summary_number(summary, key):
    """A number of summary.json, None when absent or null; an error when not a number."""
    value = summary.get(key)
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError("summary.json: '{}' is {!r}, expected a number".format(key, value))
    return float(value)


def read_snapshot_index(run_dir):
    """snapshots.pvd as a list of (time_s, label, kind, path), kind 'particles' or
    'domains'; [] when there is no snapshots.pvd."""
    path = os.path.join(run_dir, "snapshots.pvd")
    if not os.path.isfile(path):
        return []
    try:
        root = ElementTree.parse(path).getroot()
    except (OSError, ElementTree.ParseError) as e:
        raise InputError("snapshots.pvd: not readable XML: {}".format(e)) from None
    entries = []
    for data_set in root.iter("DataSet"):
        file_name = data_set.get("file")
        try:
            time = float(data_set.get("timestep"))
        except (TypeError, ValueError):
            raise InputError(
                "snapshots.pvd: DataSet '{}' has no numeric timestep".format(file_name)
            ) from None
        if not file_name:
            raise InputError("snapshots.pvd: a DataSet without a file attribute")
        stem = os.path.basename(file_name)
        for kind in ("particles", "domains"):
            suffix = "_" + kind + ".vtp"
            if stem.endswith(suffix):
                label = stem[: -len(suffix)]
                entries.append((time, label, kind, os.path.join(run_dir, file_name)))
    return entries


def _split_appended_data(data):
    """The XML of a .vtp file's bytes without the raw bytes of its <AppendedData> (which
    are no XML), and those bytes (from after the '_' to the last </AppendedData>); None
    when the file has no appended data."""
    start = data.find(b"<AppendedData")
    if start < 0:
        return data, None
    tag_end = data.find(b">", start)
    close = data.rfind(b"</AppendedData>")
    underscore = data.find(b"_", tag_end)
    if tag_end < 0 or close < 0 or underscore < 0 or underscore > close:
        raise ValueError("an <AppendedData> section without its '_' or its end")
    return data[: tag_end + 1] + data[close:], data[underscore + 1 : close]


_VTK_TYPES = {"Float64": "<f8", "Float32": "<f4", "Int64": "<i8", "Int32": "<i4",
              "Int16": "<i2", "Int8": "<i1", "UInt64": "<u8", "UInt32": "<u4",
              "UInt16": "<u2", "UInt8": "<u1"}


def _appended_bytes(appended, offset, what):
    """The uncompressed bytes of the array at `offset` into the appended data: VTK's
    byte count and bytes, or (zlib) its header [#blocks][block size][last partial block
    size, 0 if full][compressed size of each block] and the blocks' zlib streams."""
    raw, word, compressed = appended["bytes"], appended["header_size"], appended["zlib"]
    header_type = "<u8" if word == 8 else "<u4"

    def words(at, count):
        if at + word * count > len(raw):
            raise InputError("{}: the appended data end inside a header".format(what))
        return [int(v) for v in np.frombuffer(raw, dtype=header_type, count=count, offset=at)]

    if not compressed:
        (size,) = words(offset, 1)
        begin = offset + word
        if begin + size > len(raw):
            raise InputError("{}: the appended data end inside an array".format(what))
        return raw[begin : begin + size]
    blocks, block_size, last_size = words(offset, 3)
    sizes = words(offset + 3 * word, blocks)
    at = offset + (3 + blocks) * word
    out = []
    for b, size in enumerate(sizes):
        expected = last_size if b + 1 == blocks and last_size else block_size
        try:
            block = zlib.decompress(raw[at : at + size])
        except zlib.error as e:
            raise InputError("{}: block {} does not inflate: {}".format(what, b, e)) from None
        if len(block) != expected:
            raise InputError("{}: block {} inflates to {} bytes, expected {}".format(
                what, b, len(block), expected))
        out.append(block)
        at += size
    return b"".join(out)


def _data_array_values(array, what, appended=None):
    name = "{}: DataArray '{}'".format(what, array.get("Name"))
    if array.get("format") == "appended":
        dtype = _VTK_TYPES.get(array.get("type"))
        if appended is None or dtype is None or array.get("offset") is None:
            raise InputError("{}: appended data that cannot be read (type {!r})".format(
                name, array.get("type")))
        data = _appended_bytes(appended, int(array.get("offset")), name)
        if len(data) % np.dtype(dtype).itemsize:
            raise InputError("{}: not a whole number of {} values".format(name, array.get("type")))
        return np.frombuffer(data, dtype=dtype).astype(float)
    text = array.text or ""
    try:
        return np.array([float(v) for v in text.split()], dtype=float)
    except ValueError:
        raise InputError("{} holds a non-number".format(name)) from None


def read_vtp(path):
    """A .vtp file of vtk_writer (ascii, or binary: raw appended data, zlib-compressed):
    points (n x 2, m), polygons (list of point-index arrays), point and cell data arrays
    by name."""
    name = os.path.relpath(path, os.path.dirname(os.path.dirname(path)))
    if not os.path.isfile(path):
        raise MissingInput(name)
    try:
        with open(path, "rb") as f:
            xml, raw = _split_appended_data(f.read())
        root = ElementTree.fromstring(xml)
    except (OSError, ValueError, ElementTree.ParseError) as e:
        raise InputError("{}: not readable XML: {}".format(name, e)) from None
    appended = None
    if raw is not None:
        if root.get("byte_order") != "LittleEndian":
            raise InputError("{}: binary data not in LittleEndian order".format(name))
        compressor = root.get("compressor")
        if compressor not in (None, "vtkZLibDataCompressor"):
            raise InputError("{}: compressor {} is not read".format(name, compressor))
        appended = {"bytes": raw, "header_size": 8 if root.get("header_type") == "UInt64" else 4,
                    "zlib": compressor is not None}
    piece = root.find("PolyData/Piece")
    if piece is None:
        raise InputError("{}: no PolyData/Piece element".format(name))
    points_array = piece.find("Points/DataArray")
    if points_array is None:
        raise InputError("{}: no Points".format(name))
    points = _data_array_values(points_array, name, appended)
    if points.size % 3 != 0:
        raise InputError("{}: {} point coordinates, not a multiple of 3".format(name, points.size))
    points = points.reshape(-1, 3)[:, :2]

    def arrays(section):
        out = {}
        element = piece.find(section)
        if element is not None:
            for array in element.findall("DataArray"):
                out[array.get("Name")] = _data_array_values(array, name, appended)
        return out

    polygons = []
    polys = piece.find("Polys")
    if polys is not None:
        cells = {a.get("Name"): a for a in polys.findall("DataArray")}
        if "connectivity" in cells and "offsets" in cells:
            connectivity = _data_array_values(cells["connectivity"], name, appended).astype(int)
            offsets = _data_array_values(cells["offsets"], name, appended).astype(int)
            begin = 0
            for end in offsets:
                if end < begin + 3 or end > connectivity.size:
                    raise InputError("{}: Polys offsets are not increasing by >= 3".format(name))
                polygon = connectivity[begin:end]
                if polygon.min() < 0 or polygon.max() >= len(points):
                    raise InputError("{}: a polygon names a point out of range".format(name))
                polygons.append(polygon)
                begin = end
    return {
        "name": name,
        "points": points,
        "polygons": polygons,
        "point_data": arrays("PointData"),
        "cell_data": arrays("CellData"),
    }


# ---------------------------------------------------------------------------------------
# The run's geometry


class Geometry:
    """Specimen rectangle and borehole, in mm, found from the particles: summary.json
    does not carry them. The rectangle is the particles' extent (centre +- radius); the
    borehole is centred on it, its radius the largest circle about the centre that no
    particle enters. A pack without a hole leaves a void of at most about one particle
    radius there, so a circle no larger than the largest particle radius means 'no
    borehole'."""

    def __init__(self, x, y, radius, source, disc=False):
        self.source = source  # what the outline is, for a figure's caption
        self.disc = disc  # a Brazilian disc: its outline is the circle in the extent
        self.x0 = float(np.min(x - radius))
        self.x1 = float(np.max(x + radius))
        self.y0 = float(np.min(y - radius))
        self.y1 = float(np.max(y + radius))
        self.cx = 0.5 * (self.x0 + self.x1)
        self.cy = 0.5 * (self.y0 + self.y1)
        free = float(np.min(np.hypot(x - self.cx, y - self.cy) - radius))
        self.borehole_radius = free if free > float(np.max(radius)) else None

    def draw(self, axes, with_borehole=True):
        if self.disc:
            diameter = 0.5 * ((self.x1 - self.x0) + (self.y1 - self.y0))
            axes.add_patch(Circle((self.cx, self.cy), 0.5 * diameter, fill=False,
                                  edgecolor="black", linewidth=1.0))
            return
        axes.add_patch(
            Rectangle(
                (self.x0, self.y0),
                self.x1 - self.x0,
                self.y1 - self.y0,
                fill=False,
                edgecolor="black",
                linewidth=1.0,
            )
        )
        if with_borehole and self.borehole_radius:
            axes.add_patch(
                Circle(
                    (self.cx, self.cy),
                    self.borehole_radius,
                    fill=False,
                    edgecolor="black",
                    linewidth=1.0,
                    linestyle="--",
                )
            )


def read_particles(run_dir):
    """particles.csv (final state): x, y, radius in mm."""
    table = read_table(os.path.join(run_dir, "particles.csv"))
    table.require("x_mm", "y_mm", "radius_mm")
    if len(table) == 0:
        raise InputError("particles.csv: no particles")
    x = table.numbers("x_mm")
    y = table.numbers("y_mm")
    r = table.numbers("radius_mm")
    if np.any(r <= 0):
        raise InputError("particles.csv: column 'radius_mm' has a value <= 0")
    return x, y, r


def snapshot_particles(snapshots, label):
    """(x, y, radius) in mm of the particles snapshot `label`, None when absent."""
    for _, l, kind, path in snapshots:
        if l == label and kind == "particles":
            vtp = read_vtp(path)
            if "radius_m" not in vtp["point_data"]:
                raise InputError("{}: no point data 'radius_m'".format(vtp["name"]))
            radius = vtp["point_data"]["radius_m"]
            if radius.size != len(vtp["points"]):
                raise InputError("{}: 'radius_m' has not one value per point".format(vtp["name"]))
            p = vtp["points"] * MM_PER_M
            return p[:, 0], p[:, 1], radius * MM_PER_M
    return None


def run_geometry(run_dir, snapshots, disc=False):
    """The geometry before loading changed it (the before_injection snapshot), else from
    the final particles.csv; None when neither exists. `disc`: a Brazilian disc's
    outline, a circle."""
    particles = snapshot_particles(snapshots, "before_injection")
    if particles is not None:
        return Geometry(*particles, "specimen outline before injection", disc)
    try:
        particles = read_particles(run_dir)
    except MissingInput:
        return None
    source = "extent of the final particles"
    return Geometry(*particles, ("disc in the " + source) if disc else source, disc)


# ---------------------------------------------------------------------------------------
# Figures


def parse_formats(text):
    """The formats of a comma-separated list, each once in the list's order; ValueError
    naming the value that is not one of FORMATS, and those."""
    formats = []
    for name in text.split(","):
        if name not in FORMATS:
            raise ValueError("'{}' is not a figure format; allowed: {} (a comma-separated "
                             "list, e.g. pdf,png)".format(name, ", ".join(FORMATS)))
        if name not in formats:
            formats.append(name)
    return formats


def figure_files(stem, formats):
    """The figure's file names, for messages: 'stem.png', or 'stem.{pdf,png}'."""
    if len(formats) == 1:
        return "{}.{}".format(stem, formats[0])
    return "{}.{{{}}}".format(stem, ",".join(formats))


def save_figure(figure, directory, stem, formats):
    """Writes the figure in each format, each under a temporary name, then renamed
    (atomic on one file system); returns the paths."""
    paths = []
    try:
        for extension in formats:
            file_name = "{}.{}".format(stem, extension)
            path = os.path.join(directory, file_name)
            temporary = os.path.join(directory, ".{}.tmp-{}".format(file_name, os.getpid()))
            try:
                # bbox_inches="tight": no label is cut off, whatever the layout left.
                figure.savefig(temporary, format=extension, dpi=DPI, bbox_inches="tight",
                               pad_inches=0.1, metadata=UNDATED.get(extension))
                os.replace(temporary, path)
            finally:
                if os.path.exists(temporary):
                    os.remove(temporary)
            paths.append(path)
    finally:
        plt.close(figure)
    return paths


def run_title(summary):
    title = summary.get("title")
    return title if isinstance(title, str) and title else None


def new_figure(context, width, height):
    """A figure with the run's title above it (none with --no-titles)."""
    figure = plt.figure(figsize=(width, height), layout="constrained")
    title = run_title(context.summary)
    if title and context.titles:
        figure.suptitle(title, fontsize=9, color="0.3")
    return figure


def set_title(context, axes, text):
    """The axes' title, none with --no-titles."""
    if context.titles:
        axes.set_title(text, fontsize=10)


def injection_start(summary, timeseries):
    """Simulated time (s) at which injection started, None for a run without one."""
    t = summary_number(summary, "injection_start_time_s")
    if t is None and timeseries is not None and timeseries.has("borehole_pressure_mpa"):
        times = timeseries.numbers("time_s")
        if times.size:
            t = float(times[0])  # the first row is the start of injection
    return t


def read_cracks(run_dir):
    table = read_table(os.path.join(run_dir, "cracks.csv"))
    table.require("time_s", "x_mm", "y_mm", "mode", "energy_j")
    modes = [m.strip() for m in table.text("mode")]
    for line, mode in enumerate(modes, start=2):
        if mode not in ("tensile", "shear"):
            raise InputError(
                "cracks.csv line {}: column 'mode': '{}', expected tensile or shear".format(
                    line, mode
                )
            )
    energy = table.numbers("energy_j")
    if np.any(energy < 0):
        raise InputError("cracks.csv: column 'energy_j' has a negative value")
    return {
        "time": table.numbers("time_s"),
        "x": table.numbers("x_mm"),
        "y": table.numbers("y_mm"),
        "tensile": np.array([m == "tensile" for m in modes], dtype=bool),
        "energy": energy,
    }


def marker_areas(energy, largest):
    """Marker area proportional to the crack energy (E12), with a visible floor."""
    if largest <= 0:
        return np.full(energy.shape, 0.3 * MAX_MARKER_AREA)
    return np.maximum(MAX_MARKER_AREA * energy / largest, MIN_MARKER_AREA)


def round_significant(value, digits=1):
    if value <= 0:
        return value
    return round(value, digits - 1 - int(math.floor(math.log10(value))))


def figure_fracture(context):
    cracks = context.cracks()
    geometry = context.geometry()
    if geometry is None:
        raise MissingInput("particles.csv")
    figure = new_figure(context, 7.0, 6.4)
    axes = figure.add_subplot()
    x, y, r = context.final_particles()
    axes.add_collection(
        EllipseCollection(
            2 * r,
            2 * r,
            np.zeros_like(r),
            units="xy",
            offsets=np.column_stack([x, y]),
            offset_transform=axes.transData,
            facecolor="0.88",
            edgecolor="0.7",
            linewidth=0.2,
        )
    )
    geometry.draw(axes)
    largest = float(np.max(cracks["energy"])) if cracks["energy"].size else 0.0
    for style, selection in ((TENSILE_STYLE, cracks["tensile"]), (SHEAR_STYLE, ~cracks["tensile"])):
        count = int(np.count_nonzero(selection))
        filled = style is TENSILE_STYLE
        axes.scatter(
            cracks["x"][selection],
            cracks["y"][selection],
            s=marker_areas(cracks["energy"][selection], largest),
            marker=style["marker"],
            facecolors=style["color"] if filled else "none",
            edgecolors=style["color"],
            linewidths=1.0,
            alpha=0.8,
            label="{} ({})".format(style["label"], count),
            zorder=3,
        )
    mode_handles = [
        Line2D([], [], linestyle="none", marker=style["marker"], markersize=8,
               markerfacecolor=style["color"] if style is TENSILE_STYLE else "none",
               markeredgecolor=style["color"],
               label="{} ({})".format(style["label"], int(np.count_nonzero(selection))))
        for style, selection in ((TENSILE_STYLE, cracks["tensile"]),
                                 (SHEAR_STYLE, ~cracks["tensile"]))
    ]
    mode_legend = axes.legend(handles=mode_handles, loc="upper left", bbox_to_anchor=(1.02, 1.0),
                              title="crack mode", fontsize=8, title_fontsize=8)
    if largest > 0:
        # Kept when the next legend replaces it, and unclipped: an artist added to the
        # axes is clipped to them, which takes it out of the tight bounding box of the
        # saved figure, and a long count (tensile (1756)) was then cut off at its edge.
        axes.add_artist(mode_legend)
        mode_legend.set_clip_on(False)
        handles = []
        for fraction in (1.0, 0.5, 0.1):
            energy = round_significant(fraction * largest)
            handles.append(
                axes.scatter([], [], s=marker_areas(np.array([energy]), largest), marker="o",
                             facecolors="none", edgecolors="0.3",
                             label="{:.2g} J".format(energy))
            )
        axes.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 0.7),
                    title="crack energy\n(marker area)", fontsize=8, title_fontsize=8,
                    labelspacing=1.2, borderpad=0.9)
    pad = 0.03 * max(geometry.x1 - geometry.x0, geometry.y1 - geometry.y0)
    axes.set_xlim(geometry.x0 - pad, geometry.x1 + pad)
    axes.set_ylim(geometry.y0 - pad, geometry.y1 + pad)
    axes.set_aspect("equal")
    axes.set_xlabel("x (mm)")
    axes.set_ylabel("y (mm)")
    total = cracks["x"].size
    set_title(
        context,
        axes,
        "Fracture: {} cracks where their bonds broke, over the final particles\n"
        "(solid: {}{})".format(
            total, geometry.source, "; dashed: borehole" if geometry.borehole_radius else ""
        ),
    )
    return figure


def fracture_direction(summary):
    """(unit vector, azimuth in degrees) of summary.json's fracture_azimuth_deg (the
    principal axis of the crack positions, degrees from +x in [0, 180)); (+x, None)
    without one (fewer than two cracks, a run that does not report it)."""
    azimuth = summary_number(summary, "fracture_azimuth_deg")
    angle = math.radians(azimuth) if azimuth is not None else 0.0
    return np.array([math.cos(angle), math.sin(angle)]), azimuth


def time_view(first, last):
    """The time axis's limits (ms) for events from `first` to `last`: a little before
    the first, a little after the last."""
    span = last - first
    margin = 0.05 * span if span > 0 else 0.05 * max(abs(first), 1.0)
    return first - margin, last + margin


def figure_crack_position(context):
    cracks = context.cracks()
    geometry = context.geometry()
    if geometry is None:
        raise MissingInput("particles.csv (the borehole centre)")
    summary = context.summary
    start = context.injection_start()
    origin = start if start is not None else 0.0
    figure = new_figure(context, 7.0, 4.8)
    axes = figure.add_subplot()
    time_ms = (cracks["time"] - origin) * 1e3
    # Signed distance from the borehole centre projected on the fracture's direction: a
    # fracture along any azimuth spreads over the axis, its two wings on either side.
    direction, azimuth = fracture_direction(summary)
    distance = ((cracks["x"] - geometry.cx) * direction[0]
                + (cracks["y"] - geometry.cy) * direction[1])
    corners = np.array([[geometry.x0, geometry.y0], [geometry.x1, geometry.y0],
                        [geometry.x0, geometry.y1], [geometry.x1, geometry.y1]])
    reach = (corners - [geometry.cx, geometry.cy]) @ direction
    centre = "borehole" if geometry.borehole_radius else "specimen"
    if geometry.borehole_radius:
        axes.axhspan(-geometry.borehole_radius, geometry.borehole_radius, color="0.9",
                     label="borehole", zorder=0)
    # The view starts a little before the first crack of the injection: the pressure
    # ramp before it has no cracks to show (the confinement's, if any, are left of it).
    of_injection = cracks["time"] >= start if start is not None else np.ones(time_ms.shape, bool)
    events = list(time_ms[of_injection])
    for key in ("crack_initiation_time_since_injection_s", "breakdown_time_since_injection_s"):
        t = summary_number(summary, key) if start is not None else None
        if t is not None:
            events.append(t * 1e3)
    for style, mode in ((TENSILE_STYLE, cracks["tensile"]), (SHEAR_STYLE, ~cracks["tensile"])):
        filled = style is TENSILE_STYLE
        selection = mode & of_injection
        axes.scatter(
            time_ms[selection],
            distance[selection],
            s=18,
            marker=style["marker"],
            facecolors=style["color"] if filled else "none",
            edgecolors=style["color"],
            linewidths=1.0,
            label="{} ({})".format(style["label"], int(np.count_nonzero(selection))),
            zorder=3,
        )
    left = None
    if events:
        left, right = time_view(min(events), max(events))
        axes.set_xlim(left, right)
    if start is not None:
        if left is None or left <= 0.0:
            axes.axvline(0.0, color="0.4", linewidth=0.8, linestyle=":", label="injection starts")
        initiation = summary_number(summary, "crack_initiation_time_since_injection_s")
        breakdown = summary_number(summary, "breakdown_time_since_injection_s")
        if initiation is not None:
            axes.axvline(initiation * 1e3, color="tab:orange", linewidth=1.0, linestyle="--",
                         label="crack initiation")
        if breakdown is not None:
            axes.axvline(breakdown * 1e3, color="tab:purple", linewidth=1.0, linestyle="-.",
                         label="breakdown (peak pressure)")
        axes.set_xlabel("time since injection started (ms)")
    else:
        axes.set_xlabel("time (ms)")
    axes.set_ylim(float(np.min(reach)), float(np.max(reach)))
    if azimuth is not None:
        axes.set_ylabel("distance from the {} centre along\nthe fracture azimuth {:.1f}\u00b0 "
                        "(mm)".format(centre, azimuth))
    else:
        axes.set_ylabel("x-distance from the {} centre (mm)".format(centre))
    hidden = int(np.count_nonzero(~of_injection)) if start is not None else 0
    set_title(
        context,
        axes,
        "Crack position along the fracture against time (tensile filled, shear open)"
        + ("" if azimuth is not None else "\n(no fracture azimuth in summary.json: along x)")
        + ("\n({} cracks of the confinement, before injection, are not shown)".format(hidden)
           if hidden else ""),
    )
    axes.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axes.grid(True, linewidth=0.3)
    return figure


def figure_borehole_pressure(context):
    timeseries = context.timeseries()
    if not timeseries.has("borehole_pressure_mpa"):
        raise MissingInput("column borehole_pressure_mpa in timeseries.csv "
                           "(not a hydraulic fracturing run)")
    if len(timeseries) == 0:
        raise MissingInput("rows in timeseries.csv (it has its header only)")
    summary = context.summary
    times = timeseries.numbers("time_s")
    pressure = timeseries.numbers("borehole_pressure_mpa")
    start = context.injection_start()
    time_ms = (times - start) * 1e3
    figure = new_figure(context, 7.0, 4.8)
    axes = figure.add_subplot()
    axes.plot(time_ms, pressure, color="black", linewidth=1.2, label="borehole pressure")
    initiation_t = summary_number(summary, "crack_initiation_time_since_injection_s")
    initiation_p = summary_number(summary, "crack_initiation_pressure_mpa")
    if initiation_t is not None and initiation_p is not None:
        axes.plot(initiation_t * 1e3, initiation_p, marker="o", markersize=8, linestyle="none",
                  markerfacecolor="tab:orange", markeredgecolor="black",
                  label="crack initiation: {:.2f} MPa at {:.3g} ms".format(initiation_p,
                                                                         initiation_t * 1e3))
    breakdown_t = summary_number(summary, "breakdown_time_since_injection_s")
    breakdown_p = summary_number(summary, "breakdown_pressure_mpa")
    if breakdown_t is not None and breakdown_p is not None:
        axes.plot(breakdown_t * 1e3, breakdown_p, marker="v", markersize=9, linestyle="none",
                  markerfacecolor="tab:purple", markeredgecolor="black",
                  label="breakdown (peak): {:.2f} MPa at {:.3g} ms".format(breakdown_p,
                                                                         breakdown_t * 1e3))
    axes.set_xlabel("time since injection started (ms)")
    axes.set_ylabel("borehole pressure (MPa)")
    axes.set_ylim(bottom=0.0)
    axes.grid(True, linewidth=0.3)
    handles, labels = axes.get_legend_handles_labels()
    if timeseries.has("cracks_tensile") and timeseries.has("cracks_shear"):
        count = timeseries.numbers("cracks_tensile") + timeseries.numbers("cracks_shear")
        twin = axes.twinx()
        line = twin.step(time_ms, count, where="post", color="tab:gray", linewidth=0.9,
                         linestyle="--", label="cracks (all, right axis)")[0]
        twin.set_ylabel("number of cracks", color="tab:gray")
        twin.tick_params(axis="y", colors="tab:gray")
        twin.set_ylim(bottom=0.0)
        twin.yaxis.set_major_locator(MaxNLocator(integer=True))  # a count
        handles.append(line)
        labels.append(line.get_label())
    axes.legend(handles, labels, fontsize=8, loc="upper left")
    rate = summary_number(summary, "pressurizing_rate_mpa_s")
    set_title(
        context,
        axes,
        "Borehole pressure during injection"
        + (" (nominal rate R = {:.6g} MPa/s)".format(rate) if rate is not None else ""),
    )
    return figure


def choose_domain_snapshot(context):
    """(label, path, why) of the domains snapshot just before the first crack of the
    injection: 'before_initiation' when the run wrote one, else the last one before the
    first crack's time; None when there is none."""
    domains = [(t, label, path) for t, label, kind, path in context.snapshots if kind == "domains"]
    if not domains:
        return None
    for t, label, path in domains:
        if label == "before_initiation":
            return label, path, "the run's before_initiation snapshot"
    start = context.injection_start()
    first_crack = summary_number(context.summary, "crack_initiation_time_s")  # run clock
    if first_crack is None:
        try:
            cracks = context.cracks()
        except MissingInput:
            cracks = None
        if cracks is not None:
            times = cracks["time"]
            if start is not None:
                times = times[times >= start]
            if times.size:
                first_crack = float(np.min(times))
    if first_crack is None:
        t, label, path = domains[-1]
        return label, path, "no crack formed: the last snapshot"
    earlier = [d for d in domains if d[0] < first_crack]
    if not earlier:
        return None
    t, label, path = earlier[-1]
    return label, path, "the last snapshot before the first crack"


def saturated_outline(points, polygons, saturated):
    """The edges of the saturated polygons that no other saturated polygon shares: the
    outline of the saturated zone, as a list of ((x0, y0), (x1, y1))."""
    count = {}
    ends = {}
    for polygon, is_saturated in zip(polygons, saturated):
        if not is_saturated:
            continue
        corners = [tuple(np.round(points[k], 12)) for k in polygon]
        for a, b in zip(corners, corners[1:] + corners[:1]):
            key = (a, b) if a <= b else (b, a)
            count[key] = count.get(key, 0) + 1
            ends[key] = (a, b)
    return [ends[key] for key, n in count.items() if n == 1]


def figure_domains(context):
    chosen = choose_domain_snapshot(context)
    if chosen is None:
        raise MissingInput("a domains snapshot before the first crack (snapshots.pvd, "
                           "snapshots/*_domains.vtp)")
    label, path, why = chosen
    vtp = read_vtp(path)
    for field in ("pressure_pa", "saturation"):
        if field not in vtp["cell_data"]:
            raise InputError("{}: no cell data '{}'".format(vtp["name"], field))
        if vtp["cell_data"][field].size != len(vtp["polygons"]):
            raise InputError("{}: cell data '{}' has not one value per polygon".format(
                vtp["name"], field))
    points = vtp["points"] * MM_PER_M
    pressure = vtp["cell_data"]["pressure_pa"] * MPA_PER_PA
    saturation = vtp["cell_data"]["saturation"]
    cavity = vtp["cell_data"].get("cavity")
    saturated = saturation >= 1.0 - 1e-9
    figure = new_figure(context, 7.0, 6.0)
    axes = figure.add_subplot()
    polygons = [points[p] for p in vtp["polygons"]]
    collection = PolyCollection(polygons, array=pressure, cmap="viridis", edgecolors="0.55",
                                linewidths=0.2)
    # A snapshot before injection is all at 0 MPa: keep a readable scale of 1 MPa then.
    collection.set_clim(0.0, max(float(np.max(pressure)) if pressure.size else 0.0, 1.0))
    axes.add_collection(collection)
    outline = saturated_outline(points, vtp["polygons"], saturated)
    if outline:
        axes.add_collection(LineCollection(outline, colors="tab:red", linewidths=1.6))
    if cavity is not None and cavity.size == len(polygons):
        for polygon, is_cavity in zip(polygons, cavity):
            if is_cavity > 0:
                axes.add_patch(Polygon(polygon, closed=True, fill=False, edgecolor="white",
                                       linewidth=1.2, linestyle="--", zorder=4))
    colour_bar = figure.colorbar(collection, ax=axes, shrink=0.85)
    colour_bar.set_label("domain fluid pressure (MPa)")
    geometry = context.geometry()
    if geometry is not None and geometry.borehole_radius:
        half = DOMAIN_VIEW_BOREHOLE_RADII * geometry.borehole_radius
        axes.set_xlim(max(geometry.x0, geometry.cx - half), min(geometry.x1, geometry.cx + half))
        axes.set_ylim(max(geometry.y0, geometry.cy - half), min(geometry.y1, geometry.cy + half))
    else:
        axes.autoscale_view()
    axes.set_aspect("equal")
    axes.set_xlabel("x (mm)")
    axes.set_ylabel("y (mm)")
    time = next(t for t, l, k, _ in context.snapshots if l == label and k == "domains")
    start = context.injection_start()
    when = ""
    if start is not None:
        when = ",\n{:.4g} ms after injection started".format((time - start) * 1e3)
    handles = [
        Line2D([], [], color="tab:red", linewidth=1.6, label="outline of the saturated zone")
    ]
    if cavity is not None and np.any(cavity > 0):
        handles.append(Line2D([], [], color="white", linewidth=1.2, linestyle="--",
                              label="borehole (cavity domain)"))
    legend = axes.legend(handles=handles, loc="upper right", fontsize=8, framealpha=0.9)
    legend.get_frame().set_facecolor("0.8")
    set_title(
        context,
        axes,
        "Fluid domains around the borehole, snapshot '{}'{}\n({}; {} of {} domains saturated)"
        .format(label, when, why, int(np.count_nonzero(saturated)), len(polygons)),
    )
    return figure


STRESS_MAPS = (
    ("stress_map_before_injection.csv", "before injection"),
    ("stress_map_before_initiation.csv", "just before crack initiation"),
)


def read_stress_map(path):
    """A stress map on its regular grid: x (nx), y (ny), sigma_1 (ny x nx, NaN where
    not valid)."""
    table = read_table(path)
    table.require("x_mm", "y_mm", "sigma_1_mpa", "sigma_2_mpa", "valid")
    name = table.name
    if len(table) == 0:
        raise InputError("{}: no grid points".format(name))
    x = table.numbers("x_mm")
    y = table.numbers("y_mm")
    valid = table.numbers("valid")
    if not np.all((valid == 0) | (valid == 1)):
        raise InputError("{}: column 'valid' has a value other than 0 or 1".format(name))
    sigma_1 = table.numbers("sigma_1_mpa", allow_empty=True)
    sigma_2 = table.numbers("sigma_2_mpa", allow_empty=True)
    good = valid == 1
    for column, values in (("sigma_1_mpa", sigma_1), ("sigma_2_mpa", sigma_2)):
        if np.any(np.isnan(values[good])):
            line = int(np.flatnonzero(good & np.isnan(values))[0]) + 2
            raise InputError("{} line {}: column '{}' is empty at a valid point".format(
                name, line, column))
    if np.any(sigma_1[good] < sigma_2[good] - 1e-9 * (1 + np.abs(sigma_1[good]))):
        raise InputError("{}: column 'sigma_1_mpa' is below 'sigma_2_mpa' somewhere "
                         "(expected sigma_1 >= sigma_2)".format(name))
    xs = np.unique(x)
    ys = np.unique(y)
    if xs.size * ys.size != len(table):
        raise InputError("{}: {} rows are not a regular grid ({} distinct x_mm x {} distinct "
                         "y_mm)".format(name, len(table), xs.size, ys.size))
    grid = np.full((ys.size, xs.size), np.nan)
    seen = np.zeros((ys.size, xs.size), dtype=bool)
    i = np.searchsorted(xs, x)
    j = np.searchsorted(ys, y)
    seen[j, i] = True
    if not np.all(seen):
        raise InputError("{}: rows are not a regular grid (a point appears twice)".format(name))
    grid[j, i] = np.where(good, sigma_1, np.nan)
    return xs, ys, grid


def cell_edges(centres):
    if centres.size == 1:
        return np.array([centres[0] - 0.5, centres[0] + 0.5])
    middle = 0.5 * (centres[1:] + centres[:-1])
    return np.concatenate([[2 * centres[0] - middle[0]], middle, [2 * centres[-1] - middle[-1]]])


def stress_colour_scale(values):
    """(colour map, vmin, vmax) of the stress maps, one for all panels: where the values
    have both signs a diverging map centred on zero (red compression, blue tension, the
    same intensity for the same magnitude); where they have one sign a sequential map
    over their range (reds for compression, blues for tension: the same meaning of the
    colours)."""
    if values.size == 0:
        return "YlOrRd", 0.0, 1.0
    low, high = float(np.min(values)), float(np.max(values))
    if low < 0.0 < high:
        largest = max(-low, high)
        return "RdBu_r", -largest, largest
    if high <= low:
        high = low + 1.0
    return ("YlOrRd" if high > 0.0 else "Blues_r"), low, high


def mask_borehole(xs, ys, grid, geometry):
    """The grid with the points inside the borehole masked: the IDW map is not a stress
    of the rock there."""
    if geometry is None or not geometry.borehole_radius:
        return grid
    gx, gy = np.meshgrid(xs, ys)
    inside = np.hypot(gx - geometry.cx, gy - geometry.cy) < geometry.borehole_radius
    return np.where(inside, np.nan, grid)


# The stress maps' colour where there is no value.
NO_VALUE_GREY = "0.85"


def figure_stress_maps(context):
    maps = []
    for file_name, when in STRESS_MAPS:
        try:
            maps.append((read_stress_map(os.path.join(context.run_dir, file_name)), when))
        except MissingInput:
            if any(os.path.isfile(os.path.join(context.run_dir, f)) for f, _ in STRESS_MAPS):
                say(context.quiet, "{}: panel '{}' left out: {} is missing".format(
                    figure_files("stress_maps", context.formats), when, file_name))
    if not maps:
        raise MissingInput(" and ".join(f for f, _ in STRESS_MAPS))
    geometry = context.geometry()
    maps = [((xs, ys, mask_borehole(xs, ys, grid, geometry)), when)
            for (xs, ys, grid), when in maps]
    values = np.concatenate([grid[np.isfinite(grid)] for (_, _, grid), _ in maps])
    colour_map, low, high = stress_colour_scale(values)
    summary = context.summary
    figure = new_figure(context, 5.2 * len(maps) + 1.2, 5.4)
    axes_list = figure.subplots(1, len(maps), squeeze=False)[0]
    mesh = None
    for axes, ((xs, ys, grid), when) in zip(axes_list, maps):
        mesh = axes.pcolormesh(cell_edges(xs), cell_edges(ys), np.ma.masked_invalid(grid),
                               cmap=colour_map, vmin=low, vmax=high, shading="flat")
        if geometry is not None:
            if geometry.borehole_radius:
                # The hole without values, like the points without one (not white: that
                # is zero on a diverging map), and no cell showing through its round edge.
                axes.add_patch(Circle((geometry.cx, geometry.cy), geometry.borehole_radius,
                                      facecolor=NO_VALUE_GREY, edgecolor="none", zorder=2))
            geometry.draw(axes)
        axes.set_aspect("equal")
        axes.set_xlabel("x (mm)")
        axes.set_ylabel("y (mm)")
        axes.set_facecolor(NO_VALUE_GREY)
        axes.set_title(when, fontsize=10)  # the panel's label: kept without titles
    colour_bar = figure.colorbar(mesh, ax=list(axes_list), shrink=0.85)
    colour_bar.set_label("maximum principal stress $\\sigma_1$ (MPa, compression positive)")
    if context.titles:
        figure.suptitle((run_title(summary) + "\n" if run_title(summary) else "")
                        + "Maximum principal stress $\\sigma_1$, IDW map of the particle "
                        "stresses (spec E21, E22); grey: no value (the borehole, points without a "
                        "valid value)",
                        fontsize=10)
    return figure


def figure_particle_sizes(context):
    x, y, r = context.final_particles()
    diameter = np.sort(2.0 * r)
    count = diameter.size
    by_number = np.arange(1, count + 1) / count * 100.0
    area = np.cumsum(np.pi * (0.5 * diameter) ** 2)
    by_area = area / area[-1] * 100.0
    figure = new_figure(context, 6.4, 4.8)
    axes = figure.add_subplot()
    axes.step(diameter, by_number, where="post", color="tab:blue", linewidth=1.4,
              label="by number")
    axes.step(diameter, by_area, where="post", color="tab:green", linewidth=1.4,
              linestyle="--", label="by area (= by mass: one density and thickness for all)")
    axes.set_xlabel("particle diameter (mm)")
    axes.set_ylabel("cumulative fraction finer (%)")
    axes.set_ylim(0.0, 100.0)
    axes.grid(True, linewidth=0.3)
    axes.legend(fontsize=8, loc="upper left")
    median = float(np.median(diameter))
    set_title(
        context,
        axes,
        "Particle-size distribution: {} particles, d = {:.3g} to {:.3g} mm, median {:.3g} mm"
        .format(count, diameter[0], diameter[-1], median),
    )
    return figure


# ---------------------------------------------------------------------------------------
# The figures of a platen test (UCS, Brazilian): the lab's stress-strain curve and the
# cracking against strain, in place of the hydrofrac figures' time axes.

PLATEN_SCENARIOS = ("ucs", "brazilian")
# Strains are shown in units of 10^-3: then a slope in MPa per unit is in GPa.
STRAIN_UNIT = 1.0e-3


def read_platen_series(context, *columns):
    """The columns of the platen test's timeseries.csv that a figure reads, as arrays by
    name: of time_s, axial_strain, lateral_strain, platen_force_n, axial_stress_mpa
    (strains compression positive axially, extension positive laterally, as the recorder
    writes them)."""
    table = context.timeseries()
    table.require(*columns)
    if len(table) == 0:
        raise MissingInput("rows in timeseries.csv (it has its header only)")
    return {column: table.numbers(column) for column in columns}


def elastic_fit_range(summary):
    """summary.json's elastic_fit_range: the (low, high) fractions of the peak stress
    between which hfdem measured E and nu."""
    value = summary.get("elastic_fit_range")
    if value is None:
        return None
    if (not isinstance(value, list) or len(value) != 2
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
            or not 0.0 <= value[0] < value[1] <= 1.0):
        raise InputError("summary.json: 'elastic_fit_range' is {!r}, expected [low, high] "
                         "with 0 <= low < high <= 1".format(value))
    return float(value[0]), float(value[1])


def first_crossing(stress, strain, level, end):
    """The strain where the stress first rises through `level` before row `end`, by
    linear interpolation: where hfdem's elastic fit (fit_elastic) took its ends."""
    for k in range(1, min(end, stress.size - 1) + 1):
        if stress[k - 1] < level <= stress[k]:
            f = (level - stress[k - 1]) / (stress[k] - stress[k - 1])
            return strain[k - 1] + f * (strain[k] - strain[k - 1])
    return None


def draw_elastic_secant(axes, series, peak_row, summary):
    """The secant of the elastic fit over elastic_fit_range, on the axial and on the
    lateral curve, with E and nu of summary.json in the legend. The lines go through
    the curve's points at the low end of the range with summary.json's slopes (E, and
    E / nu laterally), so they show the values reported, not a fit of their own."""
    young = summary_number(summary, "specimen_young_modulus_gpa")
    poisson = summary_number(summary, "specimen_poisson_ratio")
    fit_range = elastic_fit_range(summary)
    if young is None or fit_range is None:
        return
    constants = "E = {:.3g} GPa, $\\nu$ = {}".format(
        young, "{:.3g}".format(poisson) if poisson is not None else "not measured")
    stress = series["axial_stress_mpa"]
    peak = stress[peak_row]
    low, high = (fraction * peak for fraction in fit_range)
    axial = series["axial_strain"] / STRAIN_UNIT
    lateral = -series["lateral_strain"] / STRAIN_UNIT  # extension to the left
    levels = np.array([low, high])
    axial_lo = first_crossing(stress, axial, low, peak_row)
    if axial_lo is None:
        return
    # Slope in MPa per 10^-3 strain = E in GPa.
    axes.plot(axial_lo + (levels - low) / young, levels, color="tab:orange", linewidth=2.2,
              alpha=0.8, label="elastic fit (secant, {:.0f}-{:.0f} % of the peak):\n{}".format(
                  100 * fit_range[0], 100 * fit_range[1], constants))
    lateral_lo = first_crossing(stress, lateral, low, peak_row)
    if poisson is not None and poisson > 0 and lateral_lo is not None:
        # Laterally the slope is E / nu, to the left.
        axes.plot(lateral_lo - (levels - low) * poisson / young, levels, color="tab:orange",
                  linewidth=2.2, alpha=0.8)


def limit_lateral_view(axes, axial, lateral, peak_row):
    """Keeps the left (lateral) side of the view to what shows the test: the lateral
    gauge rides on the edge particles, which spall off after the peak and can carry it
    tens of times past the axial strain, squeezing the curves that matter into a line.
    The view reaches as far left as the axial strain reaches right, or the lateral strain
    up to the peak, whichever is more; True when the curve goes past it."""
    reach = max(float(np.max(axial)), 1.2 * float(-np.min(lateral[: peak_row + 1])))
    right = float(np.max(axial))
    margin = 0.04 * (reach + right)
    if float(np.min(lateral)) >= -reach:
        return False
    axes.set_xlim(-reach - margin, right + margin)
    return True


def ucs_stress_strain(context, axes, series):
    """Axial stress against axial strain (right) and lateral strain (left, negative),
    the peak marked with the UCS, the elastic secant with E and nu."""
    summary = context.summary
    stress = series["axial_stress_mpa"]
    axial = series["axial_strain"] / STRAIN_UNIT
    lateral = -series["lateral_strain"] / STRAIN_UNIT
    peak_row = int(np.argmax(stress))
    ucs = summary_number(summary, "ucs_mpa")
    ucs = stress[peak_row] if ucs is None else ucs
    axes.plot(axial, stress, color="black", linewidth=1.3, label="axial strain")
    axes.plot(lateral, stress, color="tab:blue", linewidth=1.3, linestyle="--",
              label="lateral strain")
    axes.plot([axial[peak_row], lateral[peak_row]], [stress[peak_row]] * 2, marker="v",
              markersize=9, linestyle="none", markerfacecolor="tab:purple",
              markeredgecolor="black", label="peak: UCS = {:.1f} MPa".format(ucs))
    axes.annotate("UCS = {:.1f} MPa".format(ucs), (axial[peak_row], stress[peak_row]),
                  xytext=(0, 9), textcoords="offset points", ha="center", fontsize=9)
    draw_elastic_secant(axes, series, peak_row, summary)
    axes.axvline(0.0, color="0.4", linewidth=0.8)
    clipped = limit_lateral_view(axes, axial, lateral, peak_row)
    axes.set_xlabel("strain ($10^{-3}$): lateral (extension) left, axial (shortening) right")
    axes.set_ylabel("axial stress (MPa)")
    return ("Uniaxial compression: axial stress against axial and lateral strain"
            + ("\n(lateral strain after the peak clipped at the left edge)" if clipped else ""))


def brazilian_nominal_stress(summary, force):
    """The nominal tensile stress 2F/(pi d t) (MPa) of each platen force, with d t from
    summary.json's tensile_strength_mpa and peak_platen_force_n (sigma_t is that of the
    peak force); None when either is absent."""
    sigma_t = summary_number(summary, "tensile_strength_mpa")
    peak_force = summary_number(summary, "peak_platen_force_n")
    if sigma_t is None or not peak_force:
        return None
    return force * (sigma_t / peak_force)


def brazilian_stress_strain(context, axes, series):
    """The nominal tensile stress 2F/(pi d t) (else the platen force) against the axial
    strain, the peak marked with sigma_t."""
    summary = context.summary
    force = series["platen_force_n"]
    axial = series["axial_strain"] / STRAIN_UNIT
    peak_row = int(np.argmax(force))
    stress = brazilian_nominal_stress(summary, force)
    if stress is not None:
        values, quantity, unit = stress, "nominal tensile stress $2F/(\\pi d t)$", "MPa"
        peak_text = "$\\sigma_t$ = {:.2f} MPa".format(summary_number(summary,
                                                                     "tensile_strength_mpa"))
    else:
        values, quantity, unit = force * 1e-3, "platen force", "kN"
        peak_text = "peak force {:.3g} kN".format(force[peak_row] * 1e-3)
    axes.plot(axial, values, color="black", linewidth=1.3, label=quantity)
    axes.plot(axial[peak_row], values[peak_row], marker="v", markersize=9, linestyle="none",
              markerfacecolor="tab:purple", markeredgecolor="black",
              label="peak: " + peak_text)
    axes.annotate(peak_text, (axial[peak_row], values[peak_row]), xytext=(0, 9),
                  textcoords="offset points", ha="center", fontsize=9)
    axes.set_xlabel("axial strain (platen displacement / diameter, $10^{-3}$)")
    axes.set_ylabel("{} ({})".format(quantity, unit))
    return "Brazilian test: {} against axial strain".format(quantity)


def figure_stress_strain(context):
    brazilian = context.summary.get("scenario") == "brazilian"
    if brazilian:
        series = read_platen_series(context, "axial_strain", "platen_force_n")
    else:
        series = read_platen_series(context, "axial_strain", "lateral_strain", "axial_stress_mpa")
    figure = new_figure(context, 7.0, 5.4)
    axes = figure.add_subplot()
    if brazilian:
        title = brazilian_stress_strain(context, axes, series)
    else:
        title = ucs_stress_strain(context, axes, series)
    axes.set_ylim(0.0, 1.12 * axes.get_ylim()[1])  # room for the peak's label
    axes.grid(True, linewidth=0.3)
    # Below the axes: inside, it hid the post-peak curve of one run or another.
    axes.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncols=2)
    set_title(context, axes, title)
    return figure


def crack_strains(cracks, series):
    """The axial strain at which each crack formed: its time interpolated in
    timeseries.csv (the strain is sampled at the output interval, the cracks exactly)."""
    return np.interp(cracks["time"], series["time_s"], series["axial_strain"]) / STRAIN_UNIT


def cumulative_curve(at, weights, start, end):
    """(x, y) of the step curve of the sum of the weights of the values `at` up to x,
    from `start` (0) to `end` (the total)."""
    order = np.argsort(at, kind="stable")
    total = np.concatenate([[0.0], np.cumsum(weights[order])])
    return np.concatenate([[start], at[order], [end]]), np.append(total, total[-1])


def figure_cracks_vs_strain(context):
    series = read_platen_series(context, "time_s", "axial_strain", "platen_force_n")
    cracks = context.cracks()
    strain = crack_strains(cracks, series)
    first = float(series["axial_strain"][0] / STRAIN_UNIT)
    last = float(np.max(series["axial_strain"]) / STRAIN_UNIT)
    figure = new_figure(context, 7.0, 4.8)
    axes = figure.add_subplot()
    for style, selection in ((TENSILE_STYLE, cracks["tensile"]), (SHEAR_STYLE, ~cracks["tensile"])):
        x, count = cumulative_curve(strain[selection], np.ones(strain[selection].size), first,
                                    last)
        axes.step(x, count, where="post", color=style["color"], linewidth=1.4,
                  label="{} cracks ({})".format(style["label"], int(count[-1])))
    axes.yaxis.set_major_locator(MaxNLocator(integer=True))  # a count
    axes.set_ylim(bottom=0.0)
    axes.set_xlabel("axial strain ($10^{-3}$)")
    axes.set_ylabel("cumulative number of cracks")
    twin = axes.twinx()
    x, energy = cumulative_curve(strain, cracks["energy"], first, last)
    line = twin.step(x, energy, where="post", color="tab:gray", linewidth=1.0, linestyle="--",
                     label="crack energy (all, right axis)")[0]
    twin.set_ylabel("cumulative crack energy (J)", color="tab:gray")
    twin.tick_params(axis="y", colors="tab:gray")
    twin.set_ylim(bottom=0.0)
    peak_row = int(np.argmax(series["platen_force_n"]))
    peak = axes.axvline(series["axial_strain"][peak_row] / STRAIN_UNIT, color="tab:purple",
                        linewidth=1.0, linestyle="-.", label="peak stress")
    axes.set_xlim(first, last)
    axes.grid(True, linewidth=0.3)
    handles = axes.get_legend_handles_labels()[0][:2] + [line, peak]
    axes.legend(handles=handles, fontsize=8, loc="upper left")
    set_title(context, axes, "Cracking against axial strain ({} cracks)".format(strain.size))
    return figure


# The figures, by the stem of their file names: those of a hydraulic fracturing run and
# those of a platen test (UCS, Brazilian), which has no borehole nor injection.
HYDROFRAC_FIGURES = (
    ("fracture", figure_fracture),
    ("crack_position_vs_time", figure_crack_position),
    ("borehole_pressure", figure_borehole_pressure),
    ("domains_before_initiation", figure_domains),
    ("stress_maps", figure_stress_maps),
    ("particle_size_distribution", figure_particle_sizes),
)
PLATEN_FIGURES = (
    ("fracture", figure_fracture),
    ("stress_strain", figure_stress_strain),
    ("cracks_vs_strain", figure_cracks_vs_strain),
    ("particle_size_distribution", figure_particle_sizes),
)
ALL_FIGURES = HYDROFRAC_FIGURES + tuple(f for f in PLATEN_FIGURES if f not in HYDROFRAC_FIGURES)


def figures_of(scenario):
    """The figures of a run of `scenario` (summary.json); all of them, each made where
    its inputs are, when the run does not say (no summary.json)."""
    if scenario in PLATEN_SCENARIOS:
        return PLATEN_FIGURES
    if scenario == "hydrofrac":
        return HYDROFRAC_FIGURES
    return ALL_FIGURES


class RunContext:
    """The run directory and its files, each read once, when a figure first asks; and
    how the figures are wanted (formats, titles)."""

    def __init__(self, run_dir, quiet, formats=(DEFAULT_FORMAT,), titles=True):
        self.run_dir = run_dir
        self.quiet = quiet
        self.formats = list(formats)
        self.titles = titles
        self.summary = read_summary(run_dir)
        self.snapshots = read_snapshot_index(run_dir)
        self._cache = {}

    def _once(self, key, read):
        if key not in self._cache:
            try:
                self._cache[key] = (read(), None)
            except (InputError, MissingInput) as e:
                self._cache[key] = (None, e)
        value, error = self._cache[key]
        if error is not None:
            raise error
        return value

    def cracks(self):
        return self._once("cracks", lambda: read_cracks(self.run_dir))

    def timeseries(self):
        return self._once("timeseries",
                          lambda: read_table(os.path.join(self.run_dir, "timeseries.csv")))

    def final_particles(self):
        return self._once("particles", lambda: read_particles(self.run_dir))

    def geometry(self):
        disc = self.summary.get("scenario") == "brazilian"
        return self._once("geometry", lambda: run_geometry(self.run_dir, self.snapshots, disc))

    def injection_start(self):
        def read():
            try:
                timeseries = self.timeseries()
            except MissingInput:
                timeseries = None
            return injection_start(self.summary, timeseries)

        return self._once("injection_start", read)


def remove_stale(directory, stem):
    """Removes the files of a figure of an earlier plotting that this one did not remake,
    in every format: they would no longer show the run's files."""
    for extension in FORMATS:
        path = os.path.join(directory, "{}.{}".format(stem, extension))
        if os.path.isfile(path):
            os.remove(path)


def make_figures(run_dir, quiet, formats=(DEFAULT_FORMAT,), titles=True):
    """Makes every figure it has the inputs for, in each of `formats`; returns the exit
    code."""
    try:
        context = RunContext(run_dir, quiet, formats, titles)
    except InputError as e:
        print("hfdem plot: error: {}".format(e), file=sys.stderr)
        return EXIT_BAD_INPUT
    directory = os.path.join(run_dir, FIGURES_DIRECTORY)
    figures = figures_of(context.summary.get("scenario"))
    # The other scenario's figures, of an earlier plotting (an older script), would look
    # like figures of this run.
    made_here = {stem for stem, _ in figures}
    for stem, _ in ALL_FIGURES:
        if stem not in made_here:
            remove_stale(directory, stem)
    failed = 0
    for stem, make in figures:
        files = figure_files(stem, context.formats)
        try:
            figure = make(context)
        except MissingInput as e:
            say(quiet, "skipped {}: missing {}".format(files, e))
            remove_stale(directory, stem)
            continue
        except InputError as e:
            print("hfdem plot: error: {} not made: {}".format(files, e), file=sys.stderr)
            failed += 1
            remove_stale(directory, stem)
            continue
        except Exception as e:  # a bug or an odd input: report it, make the others
            print("hfdem plot: error: {} not made: {}: {}".format(files, type(e).__name__, e),
                  file=sys.stderr)
            failed += 1
            plt.close("all")
            remove_stale(directory, stem)
            continue
        try:
            os.makedirs(directory, exist_ok=True)  # only once there is a figure for it
            paths = save_figure(figure, directory, stem, context.formats)
        except OSError as e:
            print("hfdem plot: error: cannot write {}: {}".format(files, e), file=sys.stderr)
            failed += 1
            continue
        for path in paths:
            say(quiet, "wrote " + path)
    return EXIT_BAD_INPUT if failed else EXIT_OK


def main(argv):
    parser = argparse.ArgumentParser(
        prog="hfdem_plot.py",
        description="Make the figures of a finished hfdem run in RUN_DIR/figures/.",
    )
    parser.add_argument("run_dir", metavar="RUN_DIR", help="the run's output directory")
    parser.add_argument("--quiet", action="store_true",
                        help="no progress lines (errors are still printed)")
    parser.add_argument("--format", default=DEFAULT_FORMAT, metavar="LIST",
                        help="figure formats, comma-separated: {} (default {}; e.g. pdf,png)"
                        .format(", ".join(FORMATS), DEFAULT_FORMAT))
    parser.add_argument("--no-titles", action="store_true",
                        help="figures without titles (for a paper's own captions)")
    arguments = parser.parse_args(argv)
    try:
        formats = parse_formats(arguments.format)
    except ValueError as e:
        print("hfdem plot: error: --format: {}".format(e), file=sys.stderr)
        return EXIT_USAGE
    if not os.path.isdir(arguments.run_dir):
        print("hfdem plot: error: {} is not a directory".format(arguments.run_dir),
              file=sys.stderr)
        return EXIT_USAGE
    return make_figures(arguments.run_dir, arguments.quiet, formats, not arguments.no_titles)


def import_plotting():
    """numpy and matplotlib (Agg, no display), into the module's globals."""
    global np, plt, Circle, Polygon, Rectangle, EllipseCollection, LineCollection
    global PolyCollection, Line2D, MaxNLocator
    try:
        import numpy as np
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.collections import EllipseCollection, LineCollection, PolyCollection
        from matplotlib.lines import Line2D
        from matplotlib.patches import Circle, Polygon, Rectangle
        from matplotlib.ticker import MaxNLocator

        # TrueType fonts in a PDF (not Type 3): what journals' submission checks ask for.
        matplotlib.rcParams["pdf.fonttype"] = 42
        # Fixed ids in an SVG (random ones by default): the same run gives the same file.
        matplotlib.rcParams["svg.hashsalt"] = "hfdem"
    except ImportError as e:
        module = getattr(e, "name", None) or str(e)
        print(
            "hfdem plot: error: the Python module '{}' is missing for {} ({}); "
            "scripts/install-dependencies.sh installs it (Debian packages python3-numpy, "
            "python3-matplotlib)".format(module, sys.executable, e),
            file=sys.stderr,
        )
        return False
    return True


if __name__ == "__main__":
    if not import_plotting():
        sys.exit(EXIT_MISSING_MODULE)
    sys.exit(main(sys.argv[1:]))
