#!/usr/bin/env python3
"""migu against VAMP on MotionBenchMaker's Fetch problems, both run in this one invocation.

VAMP is not a dependency of migu and is not shipped: point this script at a VAMP source
tree and the header-only libraries it includes (nigh, pdqsort, SIMDxorshift; Eigen from
`apt install libeigen3-dev`). It compiles `vamp_mbm.cc` with `-O3 -march=native`, runs it
and `migu bench mbm` on the same file, and prints per set: problems each planner solves
(VAMP within its own model's valid problems, migu within ours), median planning time, and
the ratio of medians.

    python3 bench/vamp_mbm/compare.py ../shared/reference/mbm/fetch_problems.json \\
        --vamp VAMP --nigh NIGH --pdqsort PDQSORT --xorshift SIMDXORSHIFT [--migu target/release/migu]

VAMP, NIGH, ... are checkouts (VAMP's headers under src/impl, nigh's under src, SIMDxorshift's
under include).
"""

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path


def write_problems(mbm: dict, out: Path) -> None:
    with out.open("w") as f:
        for name, problems in mbm["problems"].items():
            for p in problems:
                f.write(f"P {name} {p['index']} {int(p['valid'])} {p['problem']}\n")
                f.write("S " + " ".join(map(repr, p["start"])) + "\n")
                for g in p["goals"]:
                    f.write("G " + " ".join(map(repr, g)) + "\n")
                for c in p["cylinder"]:
                    v = c["position"] + c["orientation_euler_xyz"] + [c["radius"], c["length"]]
                    f.write("C " + " ".join(map(repr, v)) + "\n")
                for b in p["box"]:
                    v = b["position"] + b["orientation_euler_xyz"] + b["half_extents"]
                    f.write("B " + " ".join(map(repr, v)) + "\n")
                for s in p["sphere"]:
                    f.write("Z " + " ".join(map(repr, s["position"] + [s["radius"]])) + "\n")
                f.write("E\n")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("file", type=Path)
    ap.add_argument("--vamp", type=Path, required=True)
    ap.add_argument("--nigh", type=Path, required=True)
    ap.add_argument("--pdqsort", type=Path, required=True)
    ap.add_argument("--xorshift", type=Path, required=True)
    ap.add_argument("--migu", type=Path, default=Path("target/release/migu"))
    ap.add_argument("--time-limit", type=float, default=1.0)
    args = ap.parse_args()

    mbm = json.loads(args.file.read_text())
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        problems = tmp / "problems.txt"
        write_problems(mbm, problems)
        driver = tmp / "vamp_mbm"
        include = [
            args.vamp / "src/impl",
            args.nigh / "src",
            args.pdqsort,
            args.xorshift / "include",
            Path("/usr/include/eigen3"),
        ]
        cmd = ["g++", "-O3", "-march=native", "-std=c++17", "-w", *[f"-I{i}" for i in include],
               str(Path(__file__).with_name("vamp_mbm.cc")), "-o", str(driver)]
        subprocess.run(cmd, check=True)
        vamp_rows = [line.split() for line in subprocess.run(
            [str(driver), str(problems)], check=True, capture_output=True, text=True).stdout.splitlines()]
        ours_json = tmp / "migu.json"
        subprocess.run([str(args.migu), "bench", "mbm", str(args.file), "--time-limit",
                        str(args.time_limit), "--out", str(ours_json)], check=True,
                       stdout=subprocess.DEVNULL)
        ours = json.loads(ours_json.read_text())["problems"]

    limit_ms = args.time_limit * 1e3
    vamp = [(s, int(i), ok == "1" and float(ms) <= limit_ms, float(ms)) for s, i, ok, ms, _ in vamp_rows]
    print(f"{'set':<18} {'VAMP solved':>12} {'VAMP ms':>8} {'migu solved':>12} {'migu ms':>8} {'ratio':>6}")
    sets = sorted({r[0] for r in vamp})
    for name in sets + ["ALL"]:
        v = [r for r in vamp if name in ("ALL", r[0])]
        o = [p for p in ours if p["valid"] and name in ("ALL", p["set"])]
        vm = statistics.median(r[3] for r in v if r[2])
        om = statistics.median(p["time_ms"] for p in o if p["solved"])
        print(f"{name:<18} {sum(r[2] for r in v):>5}/{len(v):<6} {vm:>8.3f} "
              f"{sum(p['solved'] for p in o):>5}/{len(o):<6} {om:>8.3f} {om / vm:>6.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
