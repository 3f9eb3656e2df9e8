"""``orthoglide build``: build the FMUs into a folder (:func:`orthoglide.build.build_fmus`), and
their native (C99) twins into ``<folder>/native`` (:func:`native_fmus.build_native_fmus`), and the
FMI 3.0 builds of the native twins into ``<folder>/native-fmi3`` (:func:`native_fmus.fmi3.build_native_fmi3_fmus`)."""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

__all__ = ["add_build_parser"]

FLAVOURS = ("both", "python", "native")


def _build_native(args: argparse.Namespace) -> int:
    from native_fmus import NATIVE_MODELS, NativeBuildError, build_native_fmus
    from native_fmus.compiler import MINGW, CompileError
    from native_fmus.platforms import zig_cc

    try:  # the compiler of the linux and darwin binaries, checked before anything is built
        zig_cc()
    except CompileError as err:
        print(f"orthoglide build: {err}; or build with --flavour python", file=sys.stderr)
        return 1
    only = None
    if args.only:
        only = [m.model_identifier for m in NATIVE_MODELS if m.model_identifier in args.only]
        if not only:
            return 0
    win64 = shutil.which(MINGW) is not None
    if not win64:
        print(f"orthoglide build: {MINGW} not found, native FMUs without their win64 DLL "
              "(apt-get install gcc-mingw-w64-x86-64, or scripts/install-system-deps.sh)", file=sys.stderr)
    try:
        manifest = build_native_fmus(args.out, Path(args.out) / "native", only=only, win64=win64,
                                     progress=lambda line: None)
    except NativeBuildError as err:
        print(f"orthoglide build: {err}", file=sys.stderr)
        return 1
    print(f"{len(manifest['fmus'])} native FMU(s) in {Path(args.out) / 'native'} "
          f"(C sources {manifest['native_source_hash'][:12]})")
    return _build_native_fmi3(args, only, win64)


def _build_native_fmi3(args: argparse.Namespace, only, win64: bool) -> int:
    from native_fmus import NativeBuildError
    from native_fmus.fmi3 import FMI3_FOLDER, build_native_fmi3_fmus

    try:
        manifest = build_native_fmi3_fmus(args.out, Path(args.out) / FMI3_FOLDER, only=only, win64=win64,
                                          progress=lambda line: None)
    except NativeBuildError as err:
        print(f"orthoglide build: {err}", file=sys.stderr)
        return 1
    print(f"{len(manifest['fmus'])} native FMI 3.0 FMU(s) in {Path(args.out) / FMI3_FOLDER}")
    return 0


def _cmd_build(args: argparse.Namespace) -> int:
    from ..build import FMU_SOURCES, build_fmus

    known = [s.model_identifier for s in FMU_SOURCES]
    unknown = sorted(set(args.only or ()) - set(known))
    if unknown:  # a usage error, before anything is built
        raise ValueError(f"--only: unknown FMU(s) {unknown}; available: {', '.join(known)}")
    if args.flavour in ("both", "python"):
        manifest = build_fmus(args.out, only=args.only or None)
        print(f"{len(manifest['fmus'])} FMU(s) in {args.out} (source {manifest['source_hash'][:12]})")
    if args.flavour in ("both", "native"):
        return _build_native(args)
    return 0


def add_build_parser(sub) -> argparse.ArgumentParser:
    """Register ``build`` on an argparse ``subparsers`` object."""
    p = sub.add_parser("build", help="build the FMUs into a folder (default fmus/), native twins in fmus/native "
                                        "(FMI 2.0) and fmus/native-fmi3 (FMI 3.0)")
    p.add_argument("--out", default="fmus", help="destination folder (default: fmus)")
    p.add_argument("--only", nargs="*", help="model identifiers to build (default: all)")
    p.add_argument("--flavour", choices=FLAVOURS, default="both",
                   help="pythonfmu FMUs, their native (C99) twins in <out>/native and <out>/native-fmi3 (FMI "
                        "3.0; built from the pythonfmu ones, which must exist), or both (default)")
    p.set_defaults(func=_cmd_build)
    return p
