#!/usr/bin/env bash
# Checks the resume guarantee (docs/long-runs.md) on a case: runs it once without
# interruption, then, for SIGTERM and SIGKILL at 30 % and 70 % of that run's wall time,
# starts it again, kills it, resumes it with --resume, and compares every result file
# with the uninterrupted run's (summary.json without its session keys). A SIGKILLed run
# continues from its last periodic checkpoint: give the case a [checkpoint]
# interval_steps that falls several times in the run.
#
#   scripts/check-resume.sh CASE.toml [THREADS] [WORK_DIR]
#
# Exit 0 when every resumed run matches, 1 otherwise.
set -euo pipefail
case_file=$1
threads=${2:-2}
work=${3:-$(mktemp -d)}
hfdem=$(dirname "$0")/../build/hfdem
mkdir -p "$work"
run() { "$hfdem" run "$case_file" --threads "$threads" --no-plots --quiet "$@"; }
# In the background without a subshell between: the signal must reach hfdem itself.
run_in_background() { "$hfdem" run "$case_file" --threads "$threads" --no-plots --quiet "$@" &
    pid=$!; }

now() { python3 -c 'import time; print(time.monotonic())'; }
start=$(now)
run --out "$work/reference" --overwrite >/dev/null
reference_seconds=$(python3 -c "print($(now) - $start)")
echo "uninterrupted: ${reference_seconds} s"

same_summary() {
    python3 - "$1" "$2" <<'PY'
import json, sys
session = {"wall_time_s", "particle_steps_per_s", "case_file", "threads"}
a, b = (json.load(open(f + "/summary.json")) for f in sys.argv[1:3])
for s in (a, b):
    for k in session:
        s.pop(k, None)
sys.exit(0 if a == b else 1)
PY
}

failed=0
for signal in TERM KILL; do
    for fraction in 0.3 0.7; do
        out="$work/${signal}-${fraction}"
        rm -rf "$out"
        run_in_background --out "$out" >/dev/null 2>&1
        sleep "$(python3 -c "print($reference_seconds * $fraction)")"
        kill "-$signal" "$pid" 2>/dev/null || true
        status=0
        wait "$pid" 2>/dev/null || status=$?
        if [ ! -f "$out/checkpoint.bin" ]; then
            echo "SIG$signal at $fraction: no checkpoint to resume from (exit $status)"
            failed=1
            continue
        fi
        resumed_at=$(run --out "$out" --resume 2>&1 >/dev/null | sed -n 's/.*resuming from .* at step \([0-9]*\).*/\1/p')
        differ=()
        for f in summary.json cracks.csv timeseries.csv particles.csv bonds.csv snapshots.pvd \
            $(cd "$work/reference" && ls stress_map_*.csv snapshots/*.vtp 2>/dev/null); do
            if [ "$f" = summary.json ]; then
                same_summary "$work/reference" "$out" || differ+=("$f")
            elif [ -f "$work/reference/$f" ]; then
                cmp -s "$work/reference/$f" "$out/$f" || differ+=("$f")
            fi
        done
        if [ ${#differ[@]} -eq 0 ]; then
            echo "SIG$signal at $fraction: exit $status, resumed at step $resumed_at: identical"
        else
            echo "SIG$signal at $fraction: exit $status, resumed at step $resumed_at: DIFFERS: ${differ[*]}"
            failed=1
        fi
    done
done
exit $failed
