"""The ``orthoglide`` command line.

Sub-commands: ``build`` (the FMUs), ``demo`` (the plant held by gravity compensation), and the
others registered by their modules. Usage errors exit with code 2 and a one-line message.
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["main", "build_parser"]


def _cmd_build(args: argparse.Namespace) -> int:
    from .build import build_fmus

    manifest = build_fmus(args.out, only=args.only or None)
    print(f"{len(manifest['fmus'])} FMU(s) in {args.out} (source {manifest['source_hash'][:12]})")
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    from .demo import run_gravity_demo

    path = run_gravity_demo(args.fmus, args.out, stop_time=args.stop_time)
    print(f"wrote {path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="orthoglide", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("build", help="build the FMUs into a folder (default fmus/)")
    p.add_argument("--out", default="fmus", help="destination folder (default: fmus)")
    p.add_argument("--only", nargs="*", help="model identifiers to build (default: all)")
    p.set_defaults(func=_cmd_build)

    p = sub.add_parser("demo", help="simulate the plant FMU held at the isotropic point by gravity "
                                    "compensation and write a CSV")
    p.add_argument("--fmus", default="fmus", help="folder of the built FMUs (default: fmus)")
    p.add_argument("--out", default="results/demo/gravity_hold.csv", help="result CSV")
    p.add_argument("--stop-time", type=float, default=0.5, help="simulated time [s] (default 0.5)")
    p.set_defaults(func=_cmd_demo)
    _register_optional(sub)
    return parser


def _register_optional(sub) -> None:
    try:
        from orthoglide_control.design_cli import add_design_parser
    except ImportError:  # the design library is optional until it lands
        return
    add_design_parser(sub)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except (ValueError, OSError) as err:
        print(f"orthoglide {args.command}: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
