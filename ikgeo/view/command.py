"""``python -m ikgeo view``: write a standalone page of one of the book's 3D views (opens from file://)."""

from __future__ import annotations

import argparse
from pathlib import Path

from ikgeo.commands import CommandError
from ikgeo.constraints import FAMILY_NAMES
from ikgeo.view import book_view

__all__ = ["add_view_parser", "view_command"]


def add_view_parser(sub: argparse._SubParsersAction, robots: list[str], presets: list[str]) -> argparse.ArgumentParser:
    """Register the ``view`` subcommand on the subparsers ``sub``."""
    p = sub.add_parser(
        "view",
        help="write an interactive 3D view of the arm as a standalone HTML page",
        description="Write a standalone page (plotly.js, meshes and scene inlined; no network needed) of the arm "
        "under one constraint family: kind path, the arm along the decoded straight-line interpolation path of "
        "the widest pair, between its two analytic endpoints (the path's joint angles from "
        "results/<preset>/<robot>/interpolation.json, checked against its stored flange positions; the pair "
        "re-selected from the cached evaluation dataset with the study's settings); kind "
        "solutions, analytic solutions of one held-out target (from the cached evaluation dataset).",
    )
    p.add_argument("--robot", choices=robots, required=True, help="which robot")
    p.add_argument(
        "--family", choices=[*FAMILY_NAMES, "all"], default="all", help="constraint family (default: all, a menu)"
    )
    p.add_argument("--kind", choices=["path", "solutions"], default="path", help="what to show (default: path)")
    p.add_argument("--preset", choices=presets, default="cpu", help="whose results (default: cpu)")
    p.add_argument("--out", required=True, help="the HTML file to write")
    p.set_defaults(func=view_command)
    return p


def view_command(args: argparse.Namespace) -> int:
    """Write the page; bad input raises :class:`ikgeo.commands.CommandError` (one line, exit code 2)."""
    out = Path(args.out)
    if out.suffix.lower() not in (".html", ".htm"):
        raise CommandError(f"--out must name an .html file, got {args.out!r}")
    if not out.parent.is_dir():
        raise CommandError(f"--out: directory {str(out.parent)!r} does not exist")
    families = None if args.family == "all" else [args.family]
    view = book_view(args.kind, args.robot, families, args.preset)
    view.save(out)
    print(f"wrote {out} ({out.stat().st_size / 1e6:.2f} MB)")
    return 0
