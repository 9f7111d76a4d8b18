"""Runs of `hfdem run` for the calibration scripts (validation-tables.py,
poisson-ratio.py): one run into its folder, kept when it has finished, resumed when it
has a checkpoint."""

import json
import subprocess


def summary_of(run_dir):
    """The run's summary, or None when it is missing or the run did not finish."""
    path = run_dir / "summary.json"
    try:
        summary = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return None if summary.get("interrupted", True) else summary


def run_case(hfdem, case, run_dir, threads, extra=()):
    """`hfdem run CASE --out RUN_DIR` (its messages in RUN_DIR.log) unless RUN_DIR holds
    a finished run; returns "kept", "ran" or "failed (CODE)"."""
    if summary_of(run_dir) is not None:
        return "kept"
    # An unfinished run continues from its checkpoint.
    how = "--resume" if (run_dir / "checkpoint.bin").exists() else "--overwrite"
    command = [str(hfdem), "run", str(case), "--out", str(run_dir), "--threads", str(threads),
               "--quiet", "--no-plots", how, *extra]
    run_dir.mkdir(parents=True, exist_ok=True)
    with open(run_dir.parent / f"{run_dir.name}.log", "w") as log:
        result = subprocess.run(command, stdout=log, stderr=subprocess.STDOUT)
    return "ran" if result.returncode == 0 else f"failed ({result.returncode})"
