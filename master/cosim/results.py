"""Results of a run: a DataFrame with a time column, written as CSV or Parquet with a JSON sidecar.

Columns: ``time``; the master's own ``master.step`` (communication step that ended at the row),
``master.iterations``, ``master.energy_residual`` (J, cumulative) and one
``master.power_residual.<bond>`` per power bond (W); then one column per recorded element, named
``fmu.variable`` for scalars and ``fmu.variable[i]`` / ``fmu.variable[i,j]`` for vectors and matrices
(FMI's structured names). The sidecar ``NAME.json`` beside ``NAME.csv``/``NAME.parquet`` holds the
run's status, the resolved scenario, the FMUs' GUIDs and checksums, package versions and statistics.
"""

from __future__ import annotations

import datetime
import json
import platform
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from master.errors import UsageError

FORMATS = (".csv", ".parquet")
PACKAGES = ("exocosim", "fmpy", "mujoco", "numpy", "pandas", "scipy", "pydantic", "pyyaml")


class ResultError(UsageError):
    """A result file that cannot be written or read."""


@dataclass
class Result:
    """A run's recorded values and everything needed to tell how they came about."""

    frame: pd.DataFrame
    scenario: Any                    # master.cosim.scenario.Scenario, or its dict when loaded back
    fmus: dict[str, dict]
    statistics: dict[str, Any]
    status: str = "completed"        # completed | failed | interrupted
    message: str = ""
    metadata: dict[str, Any] = field(default_factory=dict)

    @property
    def completed(self) -> bool:
        return self.status == "completed"

    def vector(self, name: str) -> np.ndarray:
        """The recorded columns of one variable as an array (rows x elements), e.g. 'mass.x'."""
        columns = [c for c in self.frame.columns if c == name or c.startswith(name + "[")]
        if not columns:
            raise KeyError(f"no recorded variable {name!r}")
        return self.frame[columns].to_numpy()


def frame(columns: list[str], data: np.ndarray) -> pd.DataFrame:
    """The DataFrame of recorded rows (copied, so the run's buffers can go)."""
    return pd.DataFrame(np.array(data, copy=True), columns=columns)


def sidecar(path: Path) -> Path:
    """The metadata file beside a result file."""
    return Path(path).with_suffix(".json")


def check_writable(path: Path) -> None:
    """Fail before a run, not after it, if its result could not be written."""
    path = Path(path)
    if path.suffix not in FORMATS:
        raise ResultError(f"{path.name}: a result file ends in .csv or .parquet")
    if path.suffix == ".parquet":
        _parquet_engine()


def write(result: Result, path: Path) -> Path:
    """Write the result table and its sidecar; returns the table's path."""
    path = Path(path)
    check_writable(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".csv":
        result.frame.to_csv(path, index=False, float_format="%.17g")
    else:
        result.frame.to_parquet(path, index=False, engine=_parquet_engine())
    text = json.dumps(_finite(_metadata(result)), indent=2, default=_json_default, allow_nan=False)
    sidecar(path).write_text(text + "\n")
    return path


def load(path: Path | str) -> Result:
    """Read a result written by :func:`write` (table and sidecar) for analysis."""
    path = Path(path)
    if not path.is_file():
        raise ResultError(f"result file not found: {path}")
    table = pd.read_csv(path) if path.suffix == ".csv" else \
        pd.read_parquet(path, engine=_parquet_engine())
    meta_path = sidecar(path)
    meta = json.loads(meta_path.read_text()) if meta_path.is_file() else {}
    return Result(frame=table, scenario=meta.get("scenario"), fmus=meta.get("fmus", {}),
                  statistics=meta.get("statistics", {}), status=meta.get("status", "unknown"),
                  message=meta.get("message", ""), metadata=meta)


def _metadata(result: Result) -> dict:
    scenario = result.scenario
    dumped = scenario.model_dump(mode="json", by_alias=True) if hasattr(scenario, "model_dump") \
        else scenario
    source = getattr(scenario, "source", None)
    return {
        "status": result.status,
        "message": result.message,
        "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "scenario_file": str(source) if source else None,
        "scenario": dumped,
        "fmus": result.fmus,
        "versions": {"python": platform.python_version(), **_package_versions()},
        "statistics": result.statistics,
        "columns": list(result.frame.columns),
    }


def _package_versions() -> dict[str, str | None]:
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def _parquet_engine() -> str:
    for engine in ("pyarrow", "fastparquet"):
        try:
            __import__(engine)
            return engine
        except ImportError:
            continue
    raise ResultError("Parquet needs pyarrow or fastparquet (pip install pyarrow); or write .csv")


def _finite(value: Any) -> Any:
    """The metadata with non-finite numbers (of a diverged run) as null, so it stays valid JSON."""
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    if isinstance(value, (float, np.floating)) and not np.isfinite(value):
        return None
    return value


def _json_default(value: Any) -> Any:
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"cannot store {type(value).__name__} in a result's metadata")
