"""The ParaView files of a run read back with VTK's own readers (python3-vtk9).

Run by ctest (label validation, tests/CMakeLists.txt) as `/usr/bin/python3 -m pytest
tests/vtk`, with HFDEM_BINARY the program; skipped where the interpreter has no vtk. A
tiny mass-scaled hydrofrac case that breaks down in about a second, run twice: binary
(the default) and --ascii-vtk. Each snapshots.pvd is parsed with VTK's XML parser, each
.vtp it lists read with vtkXMLPolyDataReader, and the arrays (names, component names,
tuple counts, values) checked against particles.csv, bonds.csv and cracks.csv of the
same run, and the two encodings against each other, bit for bit.
"""

import csv
import pathlib
import subprocess
import sys
import tempfile

import numpy as np
import pytest

vtk = pytest.importorskip("vtk", reason="python3-vtk9 is not installed")
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402
sys.path.insert(0, str(pathlib.Path(__file__).parents[1] / "support"))
from tiny_case import PROGRAM, tiny_hydrofrac  # noqa: E402

TINY = tiny_hydrofrac(0.004)

PARTS = ("particles", "domains", "bonds", "cracks")  # the .pvd's part numbers
# The arrays of each part and their component names (None: a scalar array).
ARRAYS = {
    "particles": {
        "point": {"radius_m": None, "id": None, "velocity_m_s": ("x", "y", "z"),
                  "spin_rad_s": None, "rotation_rad": None,
                  "stress_xx_yy_xy_pa": ("xx", "yy", "xy"), "sigma_1_pa": None,
                  "sigma_2_pa": None, "sigma_1_angle_rad": None,
                  "fluid_force_n": ("x", "y", "z")},
        "cell": {},
    },
    "domains": {
        "point": {},
        "cell": {"pressure_pa": None, "saturation": None, "apparent_volume_m3": None,
                 "fluid_volume_m3": None, "cavity": None, "domain": None},
    },
    "bonds": {
        "point": {},
        "cell": {"normal_force_n": None, "shear_force_n": None, "moment_n_m": None,
                 "id": None, "i": None, "j": None},
    },
    "cracks": {
        "point": {},
        "cell": {"id": None, "mode": None, "criterion": None, "energy_j": None, "time_s": None,
                 "step": None, "borehole_pressure_pa": None, "bond": None},
    },
}
# cracks.csv's labels of the VTK codes (fracture/crack.hpp).
MODE_LABELS = {0: "tensile", 1: "shear"}
CRITERION_LABELS = {0: "tension", 1: "shear"}


def run_case(out, *options):
    case = out.parent / "tiny.toml"
    case.write_text(TINY)
    subprocess.run([PROGRAM, "run", str(case), "--out", str(out), "--quiet", "--no-plots",
                    *options], check=True, stdout=subprocess.DEVNULL)
    return out


@pytest.fixture(scope="module")
def runs():
    with tempfile.TemporaryDirectory(prefix="hfdem-vtk-") as tmp:
        tmp = pathlib.Path(tmp)
        (tmp / "binary").mkdir()
        (tmp / "ascii").mkdir()
        yield {"binary": run_case(tmp / "binary" / "run"),
               "ascii": run_case(tmp / "ascii" / "run", "--ascii-vtk")}


def read_table(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def column(rows, name, kind=float):
    return np.array([kind(r[name]) for r in rows])


def read_pvd(path):
    """(timestep, part, file) of each DataSet, read with VTK's XML parser."""
    parser = vtk.vtkXMLDataParser()
    parser.SetFileName(str(path))
    assert parser.Parse() == 1, path
    root = parser.GetRootElement()
    assert root.GetName() == "VTKFile" and root.GetAttribute("type") == "Collection"
    collection = root.GetNestedElement(0)
    assert collection.GetName() == "Collection"
    entries = []
    for k in range(collection.GetNumberOfNestedElements()):
        d = collection.GetNestedElement(k)
        assert d.GetName() == "DataSet"
        entries.append((float(d.GetAttribute("timestep")), int(d.GetAttribute("part")),
                        d.GetAttribute("file")))
    return entries


class Errors:
    """Collects the errors and warnings a VTK object reports (it does not raise)."""

    def __init__(self, obj):
        self.messages = []
        for event in ("ErrorEvent", "WarningEvent"):
            obj.AddObserver(event, self)

    def __call__(self, obj, event):
        self.messages.append("{} from {}".format(event, obj.GetClassName()))


def read_vtp(path):
    reader = vtk.vtkXMLPolyDataReader()
    errors = Errors(reader)
    reader.SetFileName(str(path))
    reader.Update()
    assert not errors.messages, "{}: {}".format(path, errors.messages)
    return reader.GetOutput()


def arrays(data):
    """{name: numpy array} of a vtkPointData / vtkCellData."""
    return {data.GetArrayName(k): vtk_to_numpy(data.GetArray(k))
            for k in range(data.GetNumberOfArrays())}


def check_layout(polydata, part, name):
    for where, attributes in (("point", polydata.GetPointData()),
                              ("cell", polydata.GetCellData())):
        expected = ARRAYS[part][where]
        found = [attributes.GetArrayName(k) for k in range(attributes.GetNumberOfArrays())]
        assert sorted(found) == sorted(expected), "{} {} data".format(name, where)
        tuples = polydata.GetNumberOfPoints() if where == "point" else polydata.GetNumberOfCells()
        for array_name, components in expected.items():
            a = attributes.GetArray(array_name)
            assert a.GetNumberOfTuples() == tuples, (name, array_name)
            if components is None:
                assert a.GetNumberOfComponents() == 1, (name, array_name)
                assert a.GetComponentName(0) is None, (name, array_name)
            else:
                assert a.GetNumberOfComponents() == len(components), (name, array_name)
                names = tuple(a.GetComponentName(c) for c in range(len(components)))
                assert names == components, (name, array_name)


@pytest.mark.parametrize("encoding", ["binary", "ascii"])
def test_every_file_of_the_series_reads_with_its_arrays(runs, encoding):
    out = runs[encoding]
    entries = read_pvd(out / "snapshots.pvd")
    assert len(entries) >= 8
    assert [t for t, _, _ in entries] == sorted(t for t, _, _ in entries)
    files = set()
    for _, part, file_name in entries:
        part_name = PARTS[part]
        assert file_name.endswith("_" + part_name + ".vtp"), file_name
        text = (out / file_name).read_bytes()
        if encoding == "binary":
            assert b'compressor="vtkZLibDataCompressor"' in text
            assert b'<AppendedData encoding="raw">' in text
            assert b'format="ascii"' not in text
        else:
            assert b"<AppendedData" not in text
        check_layout(read_vtp(out / file_name), part_name, file_name)
        files.add(file_name)
    assert "snapshots/final_cracks.vtp" in files
    assert len(files) == len(list((out / "snapshots").iterdir()))


@pytest.mark.parametrize("encoding", ["binary", "ascii"])
def test_final_snapshot_agrees_with_the_csv_files(runs, encoding):
    out = runs[encoding]
    particles = read_table(out / "particles.csv")
    p = read_vtp(out / "snapshots/final_particles.vtp")
    a = arrays(p.GetPointData())
    assert p.GetNumberOfPoints() == len(particles) == p.GetNumberOfVerts()
    np.testing.assert_array_equal(a["id"], column(particles, "id", int))
    xyz = vtk_to_numpy(p.GetPoints().GetData())
    np.testing.assert_allclose(xyz[:, 0] * 1e3, column(particles, "x_mm"), rtol=1e-8)
    np.testing.assert_allclose(xyz[:, 1] * 1e3, column(particles, "y_mm"), rtol=1e-8)
    np.testing.assert_array_equal(xyz[:, 2], 0.0)
    np.testing.assert_allclose(a["radius_m"] * 1e3, column(particles, "radius_mm"), rtol=1e-8)
    np.testing.assert_allclose(a["velocity_m_s"][:, 0], column(particles, "vx_m_s"),
                               rtol=1e-5, atol=1e-12)
    np.testing.assert_allclose(a["velocity_m_s"][:, 1], column(particles, "vy_m_s"),
                               rtol=1e-5, atol=1e-12)
    np.testing.assert_allclose(a["spin_rad_s"], column(particles, "spin_rad_s"),
                               rtol=1e-5, atol=1e-12)
    assert np.all(a["sigma_1_pa"] >= a["sigma_2_pa"])

    bonds = [r for r in read_table(out / "bonds.csv") if r["intact"] == "1"]
    b = read_vtp(out / "snapshots/final_bonds.vtp")
    c = arrays(b.GetCellData())
    assert b.GetNumberOfLines() == len(bonds)
    for name in ("id", "i", "j"):
        np.testing.assert_array_equal(c[name], column(bonds, name, int))
    np.testing.assert_allclose(c["normal_force_n"], column(bonds, "normal_force_n"),
                               rtol=1e-8, atol=1e-9)

    cracks = read_table(out / "cracks.csv")
    k = read_vtp(out / "snapshots/final_cracks.vtp")
    c = arrays(k.GetCellData())
    assert len(cracks) > 0 and k.GetNumberOfLines() == len(cracks)
    np.testing.assert_array_equal(c["id"], column(cracks, "id", int))
    assert [MODE_LABELS[m] for m in c["mode"]] == [r["mode"] for r in cracks]
    assert [CRITERION_LABELS[m] for m in c["criterion"]] == [r["criterion"] for r in cracks]
    for name in ("step", "bond"):
        np.testing.assert_array_equal(c[name], column(cracks, name, int))
    np.testing.assert_allclose(c["time_s"], column(cracks, "time_s"), rtol=1e-8)
    np.testing.assert_allclose(c["energy_j"], column(cracks, "energy_j"), rtol=1e-5)
    np.testing.assert_allclose(c["borehole_pressure_pa"] * 1e-6,
                               column(cracks, "borehole_pressure_mpa"), rtol=1e-5)
    # Each crack a segment of its length centred on its position.
    ends = vtk_to_numpy(k.GetPoints().GetData()).reshape(-1, 2, 3) * 1e3
    np.testing.assert_allclose(ends.mean(axis=1)[:, 0], column(cracks, "x_mm"), rtol=1e-8)
    np.testing.assert_allclose(ends.mean(axis=1)[:, 1], column(cracks, "y_mm"), rtol=1e-8)
    lengths = np.hypot(*(ends[:, 1, :2] - ends[:, 0, :2]).T)
    np.testing.assert_allclose(lengths, column(cracks, "length_mm"), rtol=1e-8)


def test_binary_and_ascii_hold_the_same_bits_in_a_fraction_of_the_size(runs):
    binary, ascii_ = runs["binary"], runs["ascii"]
    assert read_pvd(binary / "snapshots.pvd") == read_pvd(ascii_ / "snapshots.pvd")
    binary_bytes = ascii_bytes = 0
    for _, _, file_name in read_pvd(binary / "snapshots.pvd"):
        b, a = read_vtp(binary / file_name), read_vtp(ascii_ / file_name)
        np.testing.assert_array_equal(vtk_to_numpy(b.GetPoints().GetData()),
                                      vtk_to_numpy(a.GetPoints().GetData()))
        for get in (lambda d: d.GetPointData(), lambda d: d.GetCellData()):
            arrays_b, arrays_a = arrays(get(b)), arrays(get(a))
            assert arrays_b.keys() == arrays_a.keys()
            for name in arrays_b:
                np.testing.assert_array_equal(arrays_b[name], arrays_a[name], err_msg=name)
        binary_bytes += (binary / file_name).stat().st_size
        ascii_bytes += (ascii_ / file_name).stat().st_size
    assert binary_bytes < 0.5 * ascii_bytes, (binary_bytes, ascii_bytes)
