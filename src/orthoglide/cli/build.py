"""``orthoglide build``: build the FMUs into a folder (:func:`orthoglide.build.build_fmus`)."""

from __future__ import annotations

import argparse

__all__ = ["add_build_parser"]


def _cmd_build(args: argparse.Namespace) -> int:
    from ..build import build_fmus

    manifest = build_fmus(args.out, only=args.only or None)
    print(f"{len(manifest['fmus'])} FMU(s) in {args.out} (source {manifest['source_hash'][:12]})")
    return 0


def add_build_parser(sub) -> argparse.ArgumentParser:
    """Register ``build`` on an argparse ``subparsers`` object."""
    p = sub.add_parser("build", help="build the FMUs into a folder (default fmus/)")
    p.add_argument("--out", default="fmus", help="destination folder (default: fmus)")
    p.add_argument("--only", nargs="*", help="model identifiers to build (default: all)")
    p.set_defaults(func=_cmd_build)
    return p
