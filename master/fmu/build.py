"""Build the FMUs: compile each folder of ``fmu_sources/`` into ``fmus/NAME.fmu``.

(In an installed package the sources and the output folder are elsewhere: :mod:`master.locations`.)

An FMU is rebuilt only when something it is made of changed: its model.yaml, its C sources and
resources, the shared FMI layer, this build code or the MuJoCo version. A fingerprint of all of these
is stored beside the FMU. Every other command calls :func:`ensure_built`, so nobody has to build by hand.

Run as ``exocosim build [NAME ...] [--force]`` or ``python -m master.fmu.build``.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

import master.locations as locations
from master.fmu import declaration
from master.errors import UsageError

SOURCES = locations.fmu_sources()
SHARED = SOURCES / "shared"
OUTPUT = locations.fmus()
MUJOCO_LIBRARY = "libmujoco.so.4.0.1"
CFLAGS = ["-std=c11", "-O3", "-fPIC", "-shared", "-fvisibility=hidden", "-Wall", "-Wextra",
          "-Wno-unused-parameter", "-D_GNU_SOURCE", "-pthread"]


class BuildError(UsageError):
    """An FMU that could not be built (compiler error, missing toolchain or MuJoCo)."""


def mujoco_dir() -> Path:
    """The folder of the installed ``mujoco`` wheel (holds include/ and the shared library)."""
    import mujoco
    return Path(mujoco.__file__).parent


def source_dirs(root: Path = SOURCES) -> dict[str, Path]:
    """Every FMU source folder below root, by FMU name."""
    return {p.parent.name: p.parent for p in sorted(root.glob("*/model.yaml"))}


def _inputs(source: Path, decl: declaration.Declaration) -> list[Path]:
    """Every file an FMU is made of, in a stable order."""
    files = [source / "model.yaml", Path(declaration.__file__), Path(__file__)]
    files += sorted(source.glob("*.[ch]"))
    files += sorted(p for p in (source / "resources").rglob("*") if p.is_file())
    files += sorted(SHARED.glob("*.[ch]"))
    return files


def fingerprint(source: Path) -> str:
    """A hash of everything the FMU built from ``source`` depends on."""
    decl = declaration.load(source / "model.yaml")
    digest = hashlib.sha256()
    for path in _inputs(source, decl):
        digest.update(str(path.relative_to(path.parents[1])).encode())
        digest.update(path.read_bytes())
    digest.update(" ".join(CFLAGS).encode())
    if decl.uses_mujoco:
        digest.update(MUJOCO_LIBRARY.encode())
    return digest.hexdigest()


def _stamp(out_dir: Path, name: str) -> Path:
    return out_dir / f".{name}.fingerprint"


def is_stale(source: Path, out_dir: Path = OUTPUT) -> bool:
    """True if the FMU of ``source`` is missing or was built from other inputs."""
    name = source.name
    stamp = _stamp(out_dir, name)
    if not (out_dir / f"{name}.fmu").exists() or not stamp.exists():
        return True
    return stamp.read_text().strip() != fingerprint(source)


def _compile(source: Path, decl: declaration.Declaration, work: Path) -> Path:
    generated = work / "generated"
    declaration.write_generated(decl, generated)
    library = work / f"{decl.model_name}.so"
    c_files = [SHARED / "fmi2_functions.c", SHARED / "rotation.c", SHARED / "linear.c",
               *sorted(source.glob("*.c"))]
    includes = ["-I", str(generated), "-I", str(locations.fmi_headers()), "-I", str(SHARED),
                "-I", str(source)]
    links = ["-lm"]
    if decl.uses_mujoco:
        mj = mujoco_dir()
        if not (mj / MUJOCO_LIBRARY).exists():
            raise BuildError(f"{MUJOCO_LIBRARY} not found in {mj}: install mujoco==4.0.1")
        c_files.insert(2, SHARED / "mujoco_model.c")
        includes += ["-I", str(mj / "include")]
        links = [str(mj / MUJOCO_LIBRARY), "-Wl,-rpath,$ORIGIN", *links]
    compiler = os.environ.get("CC", "cc")
    if shutil.which(compiler) is None:
        raise BuildError(f"C compiler '{compiler}' not found: install gcc or set CC")
    command = [compiler, *CFLAGS, *includes, *map(str, c_files), "-o", str(library), *links]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise BuildError(f"compiling {decl.model_name} failed:\n{result.stderr}")
    return library


def build_fmu(source: Path, out_dir: Path = OUTPUT) -> Path:
    """Compile the FMU of one source folder and package it as ``out_dir/NAME.fmu``."""
    decl = declaration.load(source / "model.yaml")
    out_dir.mkdir(parents=True, exist_ok=True)
    fmu = out_dir / f"{decl.model_name}.fmu"
    stamp_value = fingerprint(source)
    with tempfile.TemporaryDirectory(prefix=f"exocosim-build-{decl.model_name}-") as tmp:
        work = Path(tmp)
        library = _compile(source, decl, work)
        packed = work / fmu.name
        with zipfile.ZipFile(packed, "w", zipfile.ZIP_DEFLATED) as z:
            z.write(work / "generated" / "modelDescription.xml", "modelDescription.xml")
            z.write(library, f"binaries/linux64/{library.name}")
            if decl.uses_mujoco:
                # Stored, not deflated: loading an instance then copies MuJoCo instead of
                # decompressing 7.5 MB, which was most of a run's start-up time.
                z.write(mujoco_dir() / MUJOCO_LIBRARY, f"binaries/linux64/{MUJOCO_LIBRARY}",
                        compress_type=zipfile.ZIP_STORED)
            resources = source / "resources"
            for path in sorted(p for p in resources.rglob("*") if p.is_file()):
                z.write(path, f"resources/{path.relative_to(resources)}")
        # Replace atomically, so a concurrent reader never sees half an FMU.
        tmp_fmu = out_dir / f".{fmu.name}.{os.getpid()}.tmp"
        shutil.copyfile(packed, tmp_fmu)
        os.replace(tmp_fmu, fmu)
    _stamp(out_dir, decl.model_name).write_text(stamp_value + "\n")
    return fmu


def ensure_built(names: list[str] | None = None, force: bool = False,
                 root: Path = SOURCES, out_dir: Path = OUTPUT) -> dict[str, Path]:
    """Build the named FMUs (all by default) that are missing or stale; return {name: fmu path}."""
    available = source_dirs(root)
    names = list(available) if names is None else names
    unknown = [n for n in names if n not in available]
    if unknown:
        raise BuildError(f"no FMU source named {unknown[0]!r} in {root} "
                         f"(available: {', '.join(available)})")
    built = {}
    for name in names:
        source = available[name]
        if force or is_stale(source, out_dir):
            # Said on stderr, so that a first run's seconds of compiling are not silence.
            print(f"building FMU {name} from {source} ...", end=" ", file=sys.stderr, flush=True)
            began = time.perf_counter()
            build_fmu(source, out_dir)
            print(f"{time.perf_counter() - began:.1f} s", file=sys.stderr, flush=True)
        built[name] = out_dir / f"{name}.fmu"
    return built


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``exocosim build``."""
    parser.add_argument("names", nargs="*", help="FMUs to build (default: all)")
    parser.add_argument("--force", action="store_true", help="rebuild even if up to date")


def command(args: argparse.Namespace) -> int:
    """Build FMUs, printing what was built; returns the exit code."""
    for name, path in ensure_built(args.names or None, force=args.force).items():
        print(f"{name}: {path}")
    return 0


if __name__ == "__main__":
    parser = argparse.ArgumentParser(prog="exocosim build", description=__doc__.splitlines()[0])
    add_arguments(parser)
    sys.exit(command(parser.parse_args()))
