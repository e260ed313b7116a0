"""Portable DEM names: configs and shipped agents name a DEM by a sample name (``"jacksboro"``) or by its file name
within the DEM folder (``"N27E086.hgt"``), never by a path of the machine that wrote them.

The DEM folder is ``$UAV_DEM_DIR`` when set, else ``../shared/data/dem`` beside the project checkout (where the
project's real tiles live); a name that is already an existing path is used as it is.
"""

from __future__ import annotations

import os
from pathlib import Path

from uav_env.io.dem_readers import SAMPLE_NAMES

DEM_DIR_VAR = "UAV_DEM_DIR"


def dem_dir() -> Path:
    """The DEM folder: ``$UAV_DEM_DIR``, else ``<checkout>/../shared/data/dem``."""
    env = os.environ.get(DEM_DIR_VAR)
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[3] / "shared" / "data" / "dem"


def resolve_dem(name: str | os.PathLike[str]) -> str | Path:
    """A sample name as it is; an existing path as it is; else the file ``name`` in :func:`dem_dir`. Raises
    ValueError naming the DEM, the folder searched and the sample names when none fits."""
    text = str(name)
    if text in SAMPLE_NAMES:
        return text
    path = Path(text)
    if path.is_file():
        return path
    candidate = dem_dir() / path.name
    if candidate.is_file():
        return candidate
    raise ValueError(
        f"dem {text!r}: no such file, nor in the DEM folder {str(dem_dir())!r} (set ${DEM_DIR_VAR}); "
        f"sample names: {list(SAMPLE_NAMES)}"
    )


def portable_dem_name(dem: str | os.PathLike[str]) -> str:
    """What a config should record for ``dem``: the sample name, or the file name within the DEM folder."""
    text = str(dem)
    return text if text in SAMPLE_NAMES else Path(text).name
