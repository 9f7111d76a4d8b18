"""hfdem from Python: cases as data, runs and parameter studies (docs/python.md).

    import hfdem
    case = hfdem.load_case("examples/reference/A1-low.toml",
                           overrides={"injection.pressurizing_rate_mpa_s": 1000})
    case["fluid.viscosity_pa_s"]                      # 0.0001
    result = hfdem.run(case, "out/A1-low-R1000", threads=2)
    result.summary["crack_initiation_pressure_mpa"]
    result.timeseries["borehole_pressure_mpa"]       # a NumPy column
    table = hfdem.sweep(case, {"fluid.viscosity_pa_s": [1e-4, 0.1]}, out="out/study", jobs=2)

    sim = hfdem.Simulation(case)     # a built specimen: step(n), read-only NumPy views
    sim.step(1000); sim.positions, sim.bond_intact, sim.cracks()

The module wraps the C++ library (the same schema, the same run as `hfdem run`, the
same batch runner as `hfdem cases`); it re-implements nothing.
"""

import json
import os
import pathlib

from ._hfdem import BatchError, Case, CheckpointError, InputError, Simulation, SimulationError
from . import _hfdem

__version__ = _hfdem.version

__all__ = ["__version__", "load_case", "run", "sweep", "Case", "Result", "Simulation", "InputError",
           "CheckpointError", "SimulationError", "BatchError"]


def _toml_value(value):
    """A Python value as the TOML text an override takes."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value) if value == value and abs(value) != float("inf") else str(value)
    if isinstance(value, str):
        return json.dumps(value)  # a JSON string is a TOML basic string
    raise TypeError(f"an override's value must be a bool, int, float or str, got {value!r}")


def _pairs(overrides):
    return [(str(k), _toml_value(v)) for k, v in (overrides or {}).items()]


def load_case(source, overrides=None):
    """A validated case from a file path or from TOML text, with `overrides`
    ({"dotted.key_unit": value}) over it. Raises InputError naming the file, the key,
    the value and what was expected (the CLI's message)."""
    if isinstance(source, pathlib.Path) or ("\n" not in str(source) and os.path.exists(source)):
        return Case._load(str(source), "", str(source), _pairs(overrides))
    if "\n" not in str(source) and str(source).endswith(".toml"):
        raise InputError(f"{source}: cannot open the case file: no such file")
    return Case._load("", str(source), "<text>", _pairs(overrides))


def _with_overrides(self, overrides):
    """The case with more overrides (the later value of a key wins)."""
    return self._with_overrides(_pairs(overrides))


def _to_dict(self):
    return {key: self[key] for key in self.keys()}


def _repr(self):
    where = self.path or "<text>"
    return f"<hfdem.Case {self.scenario} from {where}, {len(self.overrides)} override(s)>"


Case.with_overrides = _with_overrides
Case.to_dict = _to_dict
Case.__repr__ = _repr


def _read_table(path):
    import numpy
    if not path.exists() or path.stat().st_size == 0:
        return None
    table = numpy.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding="utf-8")
    return numpy.atleast_1d(table)


class Result:
    """A finished (or interrupted) run's output directory: `summary` (summary.json as a
    dict), `timeseries` and `cracks` (NumPy structured arrays with the CSV files'
    columns), `out_dir`."""

    def __init__(self, out_dir):
        self.out_dir = pathlib.Path(out_dir)
        self.summary = json.loads((self.out_dir / "summary.json").read_text())

    @property
    def timeseries(self):
        return _read_table(self.out_dir / "timeseries.csv")

    @property
    def cracks(self):
        return _read_table(self.out_dir / "cracks.csv")

    def __repr__(self):
        return f"<hfdem.Result {self.out_dir}: {self.summary.get('stop_reason', '')}>"


def run(case, out, threads=None, overwrite=False, resume=False, quiet=True, progress=None,
        ascii_vtk=False):
    """Runs `case` (a Case, a path or TOML text) into `out`, as `hfdem run` does: the
    same files, bit for bit. The GIL is released while it steps. Ctrl-C (SIGINT) or
    SIGTERM stops it with a checkpoint and a partial report, then raises
    KeyboardInterrupt; `resume=True` continues it. `progress`, if given, is called about
    once a second with a dict (phase, step, time_s, borehole_pressure_pa,
    peak_pressure_pa, cracks_tensile, cracks_shear, steps_per_s, eta_s, eta_is_bound).
    `ascii_vtk=True` writes the ParaView snapshots as text (`hfdem run --ascii-vtk`)."""
    if not isinstance(case, Case):
        case = load_case(case)
    threads = threads or os.cpu_count() or 1
    _, signal = _hfdem._run(case, str(out), int(threads), bool(overwrite), bool(resume),
                            bool(quiet), bool(ascii_vtk), progress)
    if signal:
        raise KeyboardInterrupt(f"hfdem.run stopped by signal {signal}: the checkpoint and a "
                                f"partial report are in {out}; continue with resume=True")
    return Result(out)


def sweep(case, factors, out, jobs=1, threads=None, one_at_a_time=False, quiet=True,
          ascii_vtk=False):
    """A parameter study of `case`: `factors` {"dotted.key": [values...]} as the full
    factorial (or, one_at_a_time, the base case and each value alone), or a list of
    override dicts (one case each: [{"a.b": 1}, {"a.b": 2, "c.d": "x"}]), each case a
    resolved case file in OUT/cases run by the batch runner of `hfdem cases` (resumable:
    the same call skips the finished cases). Returns the table of OUT/comparison.csv,
    whose first columns are the varied keys: a pandas DataFrame when pandas is installed,
    else a list of dicts. `ascii_vtk=True` is passed on to each run (`--ascii-vtk`)."""
    import csv
    if not isinstance(case, Case):
        case = load_case(case)
    name = pathlib.Path(case.path).stem if case.path else "case"
    if isinstance(factors, dict):
        pairs, listed = [(str(k), [_toml_value(v) for v in vs]) for k, vs in factors.items()], []
    else:  # a given list of override dicts, one case each
        pairs, listed = [], [_pairs(o) for o in factors]
        if not listed:
            raise ValueError("hfdem.sweep: an empty list of cases")
    threads = threads or (1 if jobs > 1 else (os.cpu_count() or 1))
    signal, failed = _hfdem._sweep(case, name, pairs, listed, bool(one_at_a_time), str(out),
                                   int(jobs), int(threads), bool(quiet), bool(ascii_vtk))
    if signal:
        raise KeyboardInterrupt(f"hfdem.sweep stopped by signal {signal}; the same call "
                                f"continues it")
    table_path = pathlib.Path(out) / "comparison.csv"
    try:
        import pandas
        return pandas.read_csv(table_path)
    except ImportError:
        with open(table_path, newline="") as f:
            return list(csv.DictReader(f))
