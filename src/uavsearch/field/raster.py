"""The probability map as a georeferenced raster a GIS reads: GeoTIFF, one band per step (rasterio).

Band ``b`` is the map at the ``b``-th step written, one pixel per target-grid cell, in the plane the model lies
in (:attr:`~uavsearch.scenario.geo.GeoReference.projection`: the local tangent plane centred on the grid's corner,
or the instance's projected CRS), north up.  A pixel holds the probability that the target is in that cell (and,
for a mission, has not been detected yet: the unnormalised belief after the observations, eqs. 3-5, whose sum is
one less the probability of success so far), in float64, so no mass is lost to rounding.

Each band's description is ``step k`` and its tags carry ``step``, ``time_s`` (since step 0), ``utc`` (with a start
time) and ``mass`` (the band's sum); the file's tags carry the instance, what the bands are and the unit.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..atomic import check_output_path, write_atomic
from ..errors import InputError

RASTER_SUFFIXES = (".tif", ".tiff")


def _rasterio():
    try:
        import rasterio
    except ImportError as exc:  # pragma: no cover - rasterio comes with uavsearch[field]
        raise InputError("raster", "GeoTIFF", 'needs rasterio: pip install "uavsearch[field]"') from exc
    return rasterio


def check_raster_path(path: str | os.PathLike) -> Path:
    """Refuse a raster path before any work: its suffix, and a place it can be written."""
    return check_output_path(path, "raster", RASTER_SUFFIXES)


def stage_maps(problem) -> tuple[list[np.ndarray], list[int]]:
    """The maps a planning stage plans on: the belief drifted to each step ``k = 1..K`` (eq. 1)."""
    sc = problem.scenario
    steps = list(range(1, problem.K + 1))
    return [sc.map_at(problem.time_offset + k) for k in steps], [problem.time_offset + k for k in steps]


def mission_maps(result) -> tuple[list[np.ndarray], list[int]]:
    """A flown mission's belief after each step's observations (``simulate`` keeps them for a raster)."""
    if not result.maps:
        raise InputError("raster", result.planner, "the mission kept no maps (simulate(..., keep_maps=True))")
    return list(result.maps), list(range(1, len(result.maps) + 1))


def write_probability_raster(path: str | os.PathLike, scenario, maps, steps, start_time=None,
                             what: str = "probability map") -> Path:
    """Write ``maps`` (one ``(ny, nx)`` array per entry of ``steps``, row 0 the southern row as everywhere in the
    package) as a GeoTIFF, whole or not at all; ``start_time`` (an aware datetime of step 0) gives each band its
    UTC time."""
    import datetime as dt

    from ..field.missionfile import require_geo

    geo = require_geo(scenario)
    rasterio = _rasterio()
    from rasterio.crs import CRS

    check_raster_path(path)
    if len(maps) == 0 or len(maps) != len(steps):
        raise InputError("raster", str(path), "there are no maps to write")
    data = np.stack([np.asarray(m, dtype=np.float64) for m in maps])
    if data.ndim != 3 or data.shape[1:] != tuple(scenario.shape) or not np.isfinite(data).all():
        raise InputError("raster", str(path), f"maps of shape {data.shape[1:]} are not the grid's {scenario.shape}")
    ny, nx = scenario.shape
    cell_m = scenario.cell_size * geo.metres_per_unit
    x0, y0 = geo.corner_m
    # the north-west corner and the pixel size, north up
    transform = rasterio.Affine(cell_m, 0.0, x0, 0.0, -cell_m, y0 + ny * cell_m)
    crs = CRS.from_wkt(geo.projection.to_wkt())

    def produce(tmp: Path) -> None:
        with rasterio.open(tmp, "w", driver="GTiff", width=nx, height=ny, count=len(maps), dtype="float64",
                           crs=crs, transform=transform, compress="deflate", predictor=3) as ds:
            ds.update_tags(instance=scenario.name, bands=what, unit="probability per cell",
                           cell_size_m=f"{cell_m:.12g}", TIFFTAG_SOFTWARE="uavsearch")
            for b, (m, k) in enumerate(zip(data, steps), 1):
                ds.write(m[::-1], b)                                   # row 0 north
                secs = float(k) * geo.step_seconds
                tags = {"step": int(k), "time_s": f"{secs:g}", "mass": f"{float(m.sum()):.17g}"}
                if start_time is not None:
                    utc = start_time + dt.timedelta(seconds=secs)
                    tags["utc"] = utc.isoformat(timespec="seconds").replace("+00:00", "Z")
                ds.update_tags(b, **tags)
                ds.set_band_description(b, f"step {int(k)}")

    return write_atomic(path, produce, field="raster")


__all__ = ["RASTER_SUFFIXES", "check_raster_path", "mission_maps", "stage_maps", "write_probability_raster"]
