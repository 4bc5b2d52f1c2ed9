#!/usr/bin/env python3
"""Time-optimal parameterisation side by side with toppra, in one run.

Runs `migu bench timing --export` (our timing of each geometric path: blended corners, then
TOPP-RA with an exact per-stage solve), then times the same blended paths with toppra
(PyPI `toppra`, TOPP-RA with its own QP solver) under the same joint velocity and
acceleration limits, and prints the total duration and the computation per path of both.

    bash bench/toppra/setup.sh            # a venv with toppra, once
    bench/toppra/.venv/bin/python bench/toppra/compare.py [--mbm FILE] [--problems N]

The paths toppra reads are ours, sampled every 5 mrad along their length and fitted with
toppra's cubic spline; its computation is measured from the spline to the trajectory
(constraints, the algorithm, `compute_trajectory`), ours from the waypoints to the
trajectory (blends included). Medians over `--repeats` runs per path.
"""

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import toppra as ta
import toppra.algorithm as algo
import toppra.constraint as constraint


def toppra_time(path, repeats):
    ss = np.asarray(path["ss"])
    qs = np.asarray(path["qs"])
    v = np.asarray(path["velocity"])
    a = np.asarray(path["acceleration"])
    spline = ta.SplineInterpolator(ss, qs)
    durations, times = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        vel = constraint.JointVelocityConstraint(np.vstack([-v, v]).T)
        acc = constraint.JointAccelerationConstraint(np.vstack([-a, a]).T)
        instance = algo.TOPPRA([vel, acc], spline, parametrizer="ParametrizeConstAccel")
        traj = instance.compute_trajectory(0.0, 0.0)
        times.append((time.perf_counter() - t0) * 1e3)
        durations.append(float("nan") if traj is None else traj.duration)
    return durations[-1], statistics.median(times)


def main():
    here = Path(__file__).resolve().parent
    root = here.parent.parent
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--migu", default=str(root / "target/release/migu"))
    p.add_argument("--mbm", help="a MotionBenchMaker problem file (fetch_problems.json)")
    p.add_argument("--problems", type=int, default=100)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--json", help="write the per-path rows here")
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        export = Path(tmp) / "paths.json"
        cmd = [a.migu, "bench", "timing", "--export", str(export),
               "--repeats", str(a.repeats), "--json",
               "--scenes", str(root / "domains/tabletop/scenes")]
        if a.mbm:
            cmd += ["--mbm", a.mbm, "--problems", str(a.problems)]
        ours = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
        paths = json.loads(export.read_text())
    rows = []
    for path, row in zip(paths, ours["rows"]):
        duration, ms = toppra_time(path, a.repeats)
        rows.append({**row, "toppra_s": duration, "toppra_ms": ms})
    ok = [r for r in rows if np.isfinite(r["toppra_s"])]
    total = lambda k: sum(r[k] for r in ok)
    ours_ms = statistics.median(r["optimal_ms"] for r in ok)
    toppra_ms = statistics.median(r["toppra_ms"] for r in ok)
    ratios = [r["optimal_s"] / r["toppra_s"] for r in ok if r["toppra_s"] > 0]
    print(f"{len(rows)} paths ({len(rows) - len(ok)} toppra could not time)")
    print(f"{'':24}{'stop-and-go':>14}{'migu':>12}{'toppra':>12}")
    print(f"{'total duration (s)':24}{total('stop_and_go_s'):14.2f}"
          f"{total('optimal_s'):12.2f}{total('toppra_s'):12.2f}")
    print(f"{'median ms per path':24}{'':>14}{ours_ms:12.3f}{toppra_ms:12.3f}")
    print(f"duration migu/toppra: total {total('optimal_s') / total('toppra_s'):.4f}, "
          f"median per path {statistics.median(ratios):.4f}, worst {max(ratios):.4f}")
    print(f"computation toppra/migu (medians): {toppra_ms / ours_ms:.1f}x")
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    sys.exit(main())
