"""Where exocosim's own files are, in a checkout and in an installed package alike.

The project's resources are the FMU sources (``fmu_sources/``), the shipped scenarios
(``scenarios/``) and what is built from them (the FMUs and the compiled C executor). This is the only
module that knows where they are; every other module asks it.

=============  ==================================================================================
checkout       ``master/`` beside ``pyproject.toml`` and ``fmu_sources/`` (also an editable
               install): the checkout's folders are used, FMUs are built into ``fmus/`` and the C
               executor into ``build/``
installed      a wheel or ``pip install .``: the sources and scenarios travel inside the package
               (``master/shipped/``, copied there by setup.py's build step); what is built goes to a
               user cache, ``$EXOCOSIM_CACHE``, else ``$XDG_CACHE_HOME/exocosim``, else
               ``~/.cache/exocosim``
=============  ==================================================================================
"""

from __future__ import annotations

import os
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
SHIPPED = PACKAGE / "shipped"   # the installed package's copy of fmu_sources/ and scenarios/
CACHE_VARIABLE = "EXOCOSIM_CACHE"


def checkout() -> Path | None:
    """The root of the checkout this package runs from, or None when it runs installed."""
    root = PACKAGE.parent
    if (root / "pyproject.toml").is_file() and (root / "fmu_sources").is_dir():
        return root
    return None


def _resources() -> Path:
    """The folder holding fmu_sources/ and scenarios/."""
    return checkout() or SHIPPED


def fmu_sources() -> Path:
    """The folder of the project's FMU sources (one folder with a model.yaml per FMU, and shared/)."""
    return _resources() / "fmu_sources"


def fmi_headers() -> Path:
    """The FMI 2.0 and 3.0 headers that FMPy ships (the FMUs and native.c include them)."""
    import fmpy  # only where something is compiled
    return Path(fmpy.__file__).parent / "c-code"


def scenarios() -> Path:
    """The folder of the shipped scenarios."""
    return _resources() / "scenarios"


def cache() -> Path:
    """The user cache that an installed package builds into."""
    if os.environ.get(CACHE_VARIABLE):
        return Path(os.environ[CACHE_VARIABLE])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "exocosim"


def fmus() -> Path:
    """Where the project's FMUs are built: ``fmus/`` of a checkout, else the user cache."""
    root = checkout()
    return root / "fmus" if root else cache() / "fmus"


def build() -> Path:
    """Where other built files go (the C executor, FMUs of scenario-named source folders)."""
    root = checkout()
    return root / "build" if root else cache() / "build"


def scenario_file(name: str | Path) -> Path:
    """The scenario file ``name`` stands for: the path itself when it exists or names a folder or
    suffix, else the shipped scenario of that name (``NAME`` is scenarios/NAME.yaml)."""
    path = Path(name)
    if path.exists() or path.suffix or len(path.parts) > 1:
        return path
    shipped = scenarios() / f"{path}.yaml"
    return shipped if shipped.is_file() else path
