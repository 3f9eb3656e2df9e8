"""``orthoglide references``: check the built FMUs against the committed reference results
(exit 0: every run reproduces them, 1: a difference, printed with the model, the column, the time
and its size), or ``--update`` them from the pythonfmu FMUs (:mod:`orthoglide.references`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

__all__ = ["add_references_parser"]


def _cmd_references(args: argparse.Namespace) -> int:
    from ..references import ReferenceRunError, check_references, update_references
    from ..simulation.runner import RunFailed

    if args.update:
        try:
            written = update_references(Path(args.fmus), Path(args.references), only=args.only)
        except (ReferenceRunError, RunFailed) as err:  # nothing was written
            print(f"orthoglide references: {err}", file=sys.stderr)
            return 1
        print(f"{len(written)} file(s) written in {args.references}; rebuild the FMUs so that they carry them "
              "(orthoglide build; make references does both)")
        return 0
    differences = check_references(Path(args.fmus), Path(args.references), only=args.only)
    print(f"{len(differences)} difference(s) from the references in {args.references}")
    return 1 if differences else 0


def add_references_parser(sub) -> argparse.ArgumentParser:
    """Register ``references`` on an argparse ``subparsers`` object."""
    from native_fmus.ls_ref import REFERENCES_ROOT

    p = sub.add_parser("references", help="check every built FMU (each alone, and the closed loop) against the "
                                          "committed reference results, or --update them")
    p.add_argument("--fmus", default="fmus", help="build folder (default: fmus; its native/ and native-fmi3/ "
                                                  "are checked too)")
    p.add_argument("--references", default=str(REFERENCES_ROOT),
                   help=f"reference folder (default: {REFERENCES_ROOT})")
    p.add_argument("--only", nargs="+", metavar="NAME", help="model identifiers or closed-loop reference names "
                                                             "(default: all)")
    p.add_argument("--update", action="store_true",
                   help="remake the references with the pythonfmu FMUs of --fmus and print how each file moved "
                        "(only after a deliberate model change; review that difference)")
    p.set_defaults(func=_cmd_references)
    return p
