"""The Python module against the program: the same case, the same run, the same files.

Run by pytest from scripts/test.sh (`/usr/bin/python3 -m pytest tests/python`), with the
module installed by scripts/install-python-module.sh; HFDEM_BINARY (the program) and
HFDEM_SOURCE_DIR (the tree) default to this checkout's build/hfdem and root. A tiny
mass-scaled hydrofrac case: seconds.
"""

import json
import os
import pathlib
import subprocess
import sys
import tempfile
import unittest

import hfdem

sys.path.insert(0, str(pathlib.Path(__file__).parents[1] / "support"))
from tiny_case import PROGRAM, SOURCE, tiny_hydrofrac  # noqa: E402

TINY = tiny_hydrofrac()

# The keys that say how and where a run was made, not what it gave.
SESSION_KEYS = ("wall_time_s", "case_file", "particle_steps_per_s")


def untimed(summary):
    return {k: v for k, v in summary.items() if k not in SESSION_KEYS}


def test_version():
    assert hfdem.__version__ and hfdem.__version__[0].isdigit()


class CaseAsData(unittest.TestCase):
    def test_keys_values_and_overrides(self):
        case = hfdem.load_case(SOURCE / "examples" / "reference" / "A1-low.toml")
        self.assertEqual(case.scenario, "hydrofrac")
        self.assertEqual(case["fluid.viscosity_pa_s"], 1e-4)
        self.assertEqual(case["injection.stop_at_fluid_boundary"], True)
        self.assertEqual(case["fluid.scheme"], "implicit")
        self.assertIn("rock.young_modulus_gpa", case.keys())
        slower = case.with_overrides({"injection.pressurizing_rate_mpa_s": 10,
                                      "fluid.scheme": "explicit"})
        self.assertEqual(slower["injection.pressurizing_rate_mpa_s"], 10.0)
        self.assertEqual(slower["fluid.scheme"], "explicit")
        self.assertEqual(case["injection.pressurizing_rate_mpa_s"], 100.0)  # unchanged
        self.assertNotEqual(slower.fingerprint, case.fingerprint)
        # The stop criteria are not part of the fingerprint (docs/long-runs.md).
        self.assertEqual(case.with_overrides({"injection.max_time_s": 1.0}).fingerprint,
                         case.fingerprint)
        # The resolved TOML loads back to the same case.
        self.assertEqual(hfdem.load_case(slower.to_toml()).fingerprint, slower.fingerprint)
        with self.assertRaises(KeyError):
            case["specimen.diameter_mm"]  # not applicable to a rectangle

    def test_bad_values_raise_input_error_with_the_cli_text(self):
        with self.assertRaises(hfdem.InputError) as caught:
            hfdem.load_case(TINY, overrides={"fluid.viscosity_pa_s": -1.0})
        message = str(caught.exception)
        self.assertIn("key 'fluid.viscosity_pa_s': got -1, expected 1e-6 <= value <= 1e6", message)
        with self.assertRaises(hfdem.InputError) as caught:
            hfdem.load_case(TINY, overrides={"fluid.viscosty_pa_s": 0.1})
        self.assertIn("did you mean 'viscosity_pa_s'", str(caught.exception))
        with self.assertRaises(hfdem.InputError):
            hfdem.load_case("no/such/case.toml")
        self.assertTrue(issubclass(hfdem.InputError, ValueError))


class RunAsTheProgramDoes(unittest.TestCase):
    def test_the_quickstart_as_hfdem_run(self):
        # The main job's case through both: the same summary (but for the session's keys)
        # and the same crack catalogue, byte for byte.
        quickstart = SOURCE / "examples" / "quickstart.toml"
        with tempfile.TemporaryDirectory() as tmp:
            tmp = pathlib.Path(tmp)
            subprocess.run([PROGRAM, "run", str(quickstart), "--out", str(tmp / "cli"),
                            "--threads", "2", "--quiet", "--no-plots"], check=True,
                           stdout=subprocess.DEVNULL)
            result = hfdem.run(quickstart, tmp / "api", threads=2)
            cli = json.loads((tmp / "cli" / "summary.json").read_text())
            self.assertEqual(untimed(result.summary), untimed(cli))
            self.assertEqual((tmp / "api" / "cracks.csv").read_bytes(),
                             (tmp / "cli" / "cracks.csv").read_bytes())
            self.assertGreater(result.summary["cracks_tensile"], 0)

    def test_the_same_run_as_hfdem_run(self):
        with tempfile.TemporaryDirectory() as tmp:
            tmp = pathlib.Path(tmp)
            (tmp / "tiny.toml").write_text(TINY)
            subprocess.run([PROGRAM, "run", str(tmp / "tiny.toml"), "--out", str(tmp / "cli"),
                            "--threads", "1", "--quiet", "--no-plots"], check=True,
                           stdout=subprocess.DEVNULL)
            seen = []
            result = hfdem.run(hfdem.load_case(tmp / "tiny.toml"), tmp / "api", threads=1,
                               progress=seen.append)
            cli = json.loads((tmp / "cli" / "summary.json").read_text())
            self.assertEqual(untimed(result.summary), untimed(cli))
            for name in ("cracks.csv", "timeseries.csv", "particles.csv", "bonds.csv"):
                self.assertEqual((tmp / "api" / name).read_bytes(),
                                 (tmp / "cli" / name).read_bytes(), name)
            # The progress callback: called at least once, steps never going back.
            self.assertGreater(len(seen), 0)
            self.assertIn(seen[0]["phase"], ("confinement", "injection"))
            self.assertEqual([p["step"] for p in seen], sorted(p["step"] for p in seen))
            series = result.timeseries
            rows = (tmp / "cli" / "timeseries.csv").read_text().splitlines()
            self.assertEqual(len(series), len(rows) - 1)
            self.assertEqual(list(series.dtype.names), rows[0].split(","))
            # The peak over all steps is at least the largest sampled pressure (the CSV
            # holds 9 significant digits).
            self.assertLessEqual(float(series["borehole_pressure_mpa"].max()),
                                 result.summary["breakdown_pressure_mpa"] * (1 + 1e-8))
            cracks = result.cracks
            if cracks is not None:
                self.assertIn("mode", cracks.dtype.names)
                self.assertEqual(len(cracks), result.summary["cracks_tensile"] +
                                 result.summary["cracks_shear"])
            # A fresh run refuses a directory that holds one; overwrite=True takes it.
            with self.assertRaises(Exception):
                hfdem.run(TINY, tmp / "api", threads=1)
            again = hfdem.run(TINY, tmp / "api", threads=1, overwrite=True)
            self.assertEqual(untimed(again.summary)["steps"], cli["steps"])


class BuiltSpecimen(unittest.TestCase):
    def test_views_are_live_read_only_and_physical(self):
        import numpy
        case = hfdem.load_case(TINY)
        sim = hfdem.Simulation(case)
        positions = sim.positions
        n = len(sim.radii)
        self.assertGreater(n, 100)
        self.assertEqual(positions.shape, (n, 2))
        self.assertFalse(positions.flags.writeable)
        with self.assertRaises(ValueError):
            positions[0, 0] = 1.0
        # m = rho pi r^2 t, times the case's density scaling (100).
        expected = 2620.0 * numpy.pi * sim.radii ** 2 * 1.0 * 100.0
        numpy.testing.assert_allclose(sim.masses, expected, rtol=1e-12)
        pairs = sim.bond_pairs
        self.assertEqual(pairs.shape[1], 2)
        self.assertTrue(((pairs >= 0) & (pairs < n)).all())
        self.assertTrue(sim.bond_intact.all())
        before = positions.copy()
        sim.step(200)
        self.assertEqual(sim.step_count, 200)
        self.assertAlmostEqual(sim.time_s, 200 * sim.time_step_s, delta=1e-9 * sim.time_s)
        # An unloaded specimen at rest stays at rest (to round-off: its bonds were made at
        # the packing's distances).
        self.assertLess(float(abs(positions - before).max()), 1e-15)
        self.assertEqual(sim.cracks(), [])
        # The fluid on, the borehole pumped: its pressure rises, the domains' saturations
        # stay in [0, 1] and the borehole is the one saturated domain at first.
        with self.assertRaises(ValueError):
            sim.domain_pressures()
        fluid = hfdem.Simulation(case)
        fluid.enable_fluid(injection_rate_m3_s=1e-4)
        self.assertEqual(fluid.borehole_pressure_pa, 0.0)
        fluid_positions = fluid.positions
        fluid_before = fluid_positions.copy()
        fluid.step(50)
        self.assertGreater(fluid.borehole_pressure_pa, 0.0)
        # The view taken before the steps shows the particles the pressure moved: no copy.
        self.assertGreater(float(abs(fluid_positions - fluid_before).max()), 1e-12)
        pressures, saturations = fluid.domain_pressures(), fluid.domain_saturations()
        self.assertEqual(len(pressures), len(saturations))
        self.assertTrue(((saturations >= 0) & (saturations <= 1)).all())
        self.assertAlmostEqual(float(pressures.max()), fluid.borehole_pressure_pa,
                               delta=1e-9 * fluid.borehole_pressure_pa)
        # A checkpoint restores the same state: the two go on bit for bit.
        with tempfile.TemporaryDirectory() as tmp:
            sim.checkpoint(os.path.join(tmp, "state.bin"))
            again = hfdem.Simulation.restore(case, os.path.join(tmp, "state.bin"))
            self.assertEqual(again.step_count, 200)
            sim.step(100)
            again.step(100)
            self.assertTrue(numpy.array_equal(sim.positions, again.positions))
            self.assertTrue(numpy.array_equal(sim.bond_normal_forces, again.bond_normal_forces))
            with self.assertRaises(hfdem.CheckpointError):  # another case
                hfdem.Simulation.restore(
                    case.with_overrides({"rock.young_modulus_gpa": 70}),
                    os.path.join(tmp, "state.bin"))
            sim.snapshot(tmp, "after_300_steps")
            self.assertTrue(os.path.exists(os.path.join(tmp, "snapshots.pvd")))
            particles = pathlib.Path(tmp, "snapshots", "after_300_steps_particles.vtp")
            self.assertIn(b'compressor="vtkZLibDataCompressor"', particles.read_bytes())
            sim.snapshot(tmp, "after_300_steps", ascii_vtk=True)  # the same files, as text
            self.assertIn(b'format="ascii"', particles.read_bytes())
            self.assertNotIn(b"<AppendedData", particles.read_bytes())


class Interrupt(unittest.TestCase):
    def test_ctrl_c_leaves_a_resumable_checkpoint(self):
        import signal
        import sys
        import time
        # 4 ms of injection and a checkpoint every 1000 steps: long enough to be stopped.
        text = tiny_hydrofrac(0.004) + \
            "[checkpoint]\ninterval_steps = 1000\n"
        with tempfile.TemporaryDirectory() as tmp:
            tmp = pathlib.Path(tmp)
            (tmp / "case.toml").write_text(text)
            reference = hfdem.run(tmp / "case.toml", tmp / "reference", threads=1)
            script = ("import hfdem, sys\n"
                      "hfdem.run(sys.argv[1], sys.argv[2], threads=1)\n")
            child = subprocess.Popen([sys.executable, "-c", script, str(tmp / "case.toml"),
                                      str(tmp / "stopped")], stderr=subprocess.PIPE)
            checkpoint = tmp / "stopped" / "checkpoint.bin"
            deadline = time.time() + 60
            while not checkpoint.exists() and child.poll() is None and time.time() < deadline:
                time.sleep(0.05)
            self.assertTrue(checkpoint.exists(), "no checkpoint before the run ended")
            child.send_signal(signal.SIGINT)
            _, err = child.communicate(timeout=120)
            self.assertNotEqual(child.returncode, 0)
            self.assertIn(b"KeyboardInterrupt", err)
            partial = json.loads((tmp / "stopped" / "summary.json").read_text())
            self.assertTrue(partial["interrupted"])
            resumed = hfdem.run(tmp / "case.toml", tmp / "stopped", threads=1, resume=True)
            self.assertFalse(resumed.summary["interrupted"])
            self.assertEqual(untimed(resumed.summary), untimed(reference.summary))
            self.assertEqual((tmp / "stopped" / "cracks.csv").read_bytes(),
                             (tmp / "reference" / "cracks.csv").read_bytes())


class Sweep(unittest.TestCase):
    def test_a_factorial_through_the_batch_runner(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = pathlib.Path(tmp) / "study"
            table = hfdem.sweep(hfdem.load_case(TINY),
                                {"fluid.viscosity_pa_s": [1e-4, 0.01]}, out=out, jobs=2)
            rows = table.to_dict("records") if hasattr(table, "to_dict") else table
            self.assertEqual(len(rows), 2)
            self.assertEqual([str(r["case"]) for r in rows],
                             ["case-viscosity_pa_s=0.0001", "case-viscosity_pa_s=0.01"])
            self.assertEqual([float(r["fluid.viscosity_pa_s"]) for r in rows], [1e-4, 0.01])
            self.assertTrue(all(str(r["status"]) == "finished" for r in rows))
            # A given list of cases: one per dict; the finished one is skipped.
            listed = hfdem.sweep(hfdem.load_case(TINY), [{"fluid.viscosity_pa_s": 0.01},
                                                        {"fluid.viscosity_pa_s": 0.001}],
                                 out=out, jobs=2)
            listed = listed.to_dict("records") if hasattr(listed, "to_dict") else listed
            self.assertEqual([str(r["case"]) for r in listed],
                             ["case-viscosity_pa_s=0.01", "case-viscosity_pa_s=0.001"])
            # Each case ran the resolved case with its value.
            summary = json.loads((out / "case-viscosity_pa_s=0.01" / "summary.json").read_text())
            self.assertEqual(summary["inputs"]["fluid.viscosity_pa_s"], 0.01)


if __name__ == "__main__":
    unittest.main()
