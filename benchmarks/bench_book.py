"""Notebook execution: two one-thread kernels at once against one two-thread kernel at a time.

Executes one section for both robots with ``ikgeo.book.execute`` twice in this process,
``jobs=1`` (each kernel on every core, one after the other) and ``jobs=2`` (two kernels at
once, one thread each), into a temporary book and results folder (the committed ones are
not touched), and reports the wall times and their ratio. Reduced sizes by default so it
runs in minutes; the section's own parameters can be set with ``--param key=value``.

    python benchmarks/bench_book.py [--section interpolation] [--param targets=10 --param sweep_targets=5]
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

from ikgeo.paths import write_json

DEFAULTS = {
    "interpolation": {"targets": 10, "sweep_targets": 5},
    "intrinsic_dimension": {"K": 20, "baseline_samples": 100},
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--section", default="interpolation", choices=sorted(DEFAULTS))
    ap.add_argument("--preset", default="cpu", choices=["smoke", "cpu", "paper"])
    ap.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="notebook parameter (value parsed as JSON, else kept as a string)",
    )
    ap.add_argument("--json", type=Path, default=None, help="also write the figures to this JSON file")
    args = ap.parse_args()
    params = dict(DEFAULTS[args.section])
    for item in args.param:
        if "=" not in item:
            ap.error(f"--param must be KEY=VALUE, got {item!r}")
        key, value = item.split("=", 1)
        try:
            params[key] = json.loads(value)
        except json.JSONDecodeError:
            params[key] = value
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["IKGEO_RESULTS"] = str(Path(tmp) / "results")  # kernels inherit it
        from ikgeo import book

        walls = {}
        for jobs in (1, 2):
            t0 = time.perf_counter()
            book.execute(
                [args.section],
                ["ur5", "panda"],
                args.preset,
                parameters=params,
                out_dir=Path(tmp) / f"book{jobs}",
                progress=False,
                jobs=jobs,
            )
            walls[jobs] = time.perf_counter() - t0
    out = {
        "section": args.section,
        "preset": args.preset,
        "parameters": params,
        "cores": os.cpu_count(),
        "serial_s": walls[1],
        "parallel_s": walls[2],
        "serial_over_parallel": walls[1] / walls[2],
    }
    print(
        f"{args.section} ({args.preset}, {params}), both robots on {os.cpu_count()} cores: one kernel at a time "
        f"{walls[1]:.0f} s, two at once {walls[2]:.0f} s -> {walls[1] / walls[2]:.2f}x"
    )
    if args.json:
        write_json(args.json, out, indent=2)


if __name__ == "__main__":
    main()
