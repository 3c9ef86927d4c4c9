"""Command line: ``python -m ikgeo {families,book} ...`` (see ``--help`` of each)."""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def _families(args) -> int:
    """Print the seven families with their selection vectors and intrinsic dimensions."""
    import numpy as np

    import ikgeo

    robots = [ikgeo.load_robot(name) for name in (ikgeo.ROBOTS if args.robot == "all" else [args.robot])]
    rng = np.random.default_rng(args.seed)
    head = f"{'family':<20} {'m':<9} {'k':>2}" + "".join(f" {('ID ' + r.spec.label):>10}" for r in robots)
    print(head)
    print("-" * len(head))
    samples = {r.name: r.random_configurations(10, rng) for r in robots}
    for name, fam in ikgeo.FAMILIES.items():
        row = f"{name:<20} {''.join(map(str, fam.m[:3]))}|{''.join(map(str, fam.m[3:])):<5} {fam.k:>2}"
        for r in robots:
            q = samples[r.name]
            p, R = r.fk(q)
            ranks = [np.linalg.matrix_rank(ikgeo.Constraint(name, p[i], R[i]).jacobian(r, q[i]), tol=1e-6) for i in range(len(q))]
            row += f" {r.n - int(np.median(ranks)):>10}"
        print(row)
    print("\nID = n − rank Dh_c, computed at on-manifold configurations (median of 10).")
    return 0


def _book(args) -> int:
    """Build the Jupyter Book into _build/html (warnings fail the build)."""
    cmd = [str(Path(sys.executable).with_name("jupyter-book")), "build", str(REPO), "-W", "--keep-going"]
    print("Only the kinematic foundation exists so far; building the book skeleton:", " ".join(cmd))
    return subprocess.call(cmd, cwd=REPO)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m ikgeo",
        description="ikgeo: executable edition of 'Exploring the Intrinsic Geometry of Diffusion Models "
                    "with Constrained Inverse Kinematics'.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    fam = sub.add_parser("families", help="list the seven constraint families and their intrinsic dimensions",
                         description="Print each constraint family's selection vector m, codimension k and the "
                                     "intrinsic dimension n − rank Dh_c computed for each robot.")
    fam.add_argument("--robot", choices=["ur5", "panda", "all"], default="all",
                     help="robot to compute intrinsic dimensions for (default: all)")
    fam.add_argument("--seed", type=int, default=0, help="seed of the random on-manifold configurations (default: 0)")
    fam.set_defaults(func=_families)
    book = sub.add_parser("book", help="build the Jupyter Book into _build/html",
                          description="Build the book with `jupyter-book build . -W` (a warning fails the build).")
    book.set_defaults(func=_book)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)
