"""Target motion from a particle cloud, as operational drift models give it (OpenDrift's Leeway, SAROPS).

A :class:`ParticleCloud` holds the position of every particle at every time step ``t = 0..T-1`` (model
length units east and north of the grid's south-west corner; NaN once a particle is deactivated,
stranded or outside the data) and its weight, the probability that the target is that particle.
The scenario's map at step ``t`` is the weights binned into the cells (:meth:`ParticleCloud.histogram`);
the planning problem makes one element per particle, or per group of particles every FOV sees alike
(:func:`uavsearch.problem.elements.particle_elements`), so "each element counts once" means "each
particle is found once".

The deterministic drift of eq. (1) is the case of one particle per cell, at the cell's centre, moving
``(dx, dy)`` cells per step (:func:`from_drift`); a drift that changes from step to step (a time-varying
map sequence whose mass keeps its identity) is :func:`from_drift_sequence`; ``tests/test_particles.py`` checks that both give the
same model and the same optimum on the paper's instances.  A particle outside the grid is outside the
search area: it counts as lost, as mass drifted off the map does in eq. (1).

Files (docs/instance-format.md):

* CSV with a header: ``particle, time, x, y[, weight]`` (model units, ``time`` an integer step) or
  ``particle, time, lat, lon[, weight]`` (degrees, the instance's ``geo`` turns them into model units;
  ``time`` may then be ``time_s``, seconds since the first step, a multiple of ``geo.step_seconds``);
* NetCDF as OpenDrift writes it (read with xarray): variables ``lon(trajectory, time)``,
  ``lat(trajectory, time)``, a ``time`` coordinate, optional ``weight(trajectory)``; times must be
  multiples of the instance's step.  Missing weights mean equal weights summing to 1.
"""

from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError

#: refuse clouds larger than this (particles x steps) before reading them whole
MAX_PARTICLE_STEPS = 50_000_000


@dataclass(frozen=True, eq=False)
class ParticleCloud:
    x: np.ndarray          # (T, P) model units; NaN: inactive
    y: np.ndarray          # (T, P)
    weight: np.ndarray     # (P,) w_p >= 0, sum <= 1
    #: merge particles every FOV sees alike into one element (exact; off only to compare with eq. 1 cell by cell)
    group: bool = True

    def __post_init__(self) -> None:
        x, y, w = (np.asarray(a, dtype=float) for a in (self.x, self.y, self.weight))
        if x.ndim != 2 or x.shape != y.shape or x.shape[0] < 1 or x.shape[1] < 1:
            raise InputError("particles", f"shape {x.shape}", "positions must be (steps, particles) arrays of one shape")
        if w.shape != (x.shape[1],):
            raise InputError("particles.weight", f"shape {w.shape}", f"needs one weight per particle ({x.shape[1]})")
        if not np.isfinite(w).all() or (w < 0).any():
            raise InputError("particles.weight", "non-finite or negative", "weights must be finite and >= 0")
        if w.sum() > 1 + 1e-9:
            raise InputError("particles.weight", f"sum {w.sum():.6g}", "the weights are probabilities: sum <= 1")
        for a, n in ((x, "x"), (y, "y")):
            if np.isinf(a).any():
                raise InputError(f"particles.{n}", "inf", "positions must be finite or NaN (inactive)")
        for a in (x, y, w):
            a.setflags(write=False)
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "y", y)
        object.__setattr__(self, "weight", w)

    @property
    def steps(self) -> int:
        return int(self.x.shape[0])

    @property
    def size(self) -> int:
        return int(self.x.shape[1])

    def at(self, t: int) -> tuple[np.ndarray, np.ndarray]:
        """Positions at step ``t``; a step beyond the data is refused (the planner must not guess)."""
        if not 0 <= t < self.steps:
            raise InputError("K", t, f"the particle data cover steps 0..{self.steps - 1}; plan a shorter horizon "
                                     "or drift the particles further")
        return self.x[t], self.y[t]

    def inside(self, t: int, extent: tuple[float, float]) -> np.ndarray:
        """Particles active and inside the search area at step ``t``."""
        x, y = self.at(t)
        w, h = extent
        return np.isfinite(x) & np.isfinite(y) & (x >= 0) & (x < w) & (y >= 0) & (y < h)

    def histogram(self, t: int, shape: tuple[int, int], cell_size: float) -> np.ndarray:
        """The map at step ``t``: the weights of the particles in each cell (``(ny, nx)``)."""
        ny, nx = shape
        ok = self.inside(t, (nx * cell_size, ny * cell_size))
        x, y = self.at(t)
        ix = np.floor(x[ok] / cell_size).astype(np.int64)
        iy = np.floor(y[ok] / cell_size).astype(np.int64)
        out = np.zeros(ny * nx)
        np.add.at(out, iy * nx + ix, self.weight[ok])
        return out.reshape(ny, nx)

    def later(self, t: int) -> ParticleCloud:
        """The cloud from step ``t`` on (step ``t`` becomes step 0)."""
        return ParticleCloud(self.x[t:], self.y[t:], self.weight, self.group)


def from_drift(prior: np.ndarray, dx: int, dy: int, cell_size: float, steps: int) -> ParticleCloud:
    """Eq. (1) as particles: one per cell of positive mass, at its centre, moving ``(dx, dy)`` cells a step."""
    ny, nx = prior.shape
    cells = np.flatnonzero(prior.ravel() > 0)
    iy, ix = np.divmod(cells, nx)
    t = np.arange(steps)[:, None]
    x = (ix[None, :] + 0.5 + dx * t) * cell_size
    y = (iy[None, :] + 0.5 + dy * t) * cell_size
    return ParticleCloud(x.astype(float), y.astype(float), prior.ravel()[cells].astype(float), group=False)


def from_drift_sequence(prior: np.ndarray, shifts, cell_size: float) -> ParticleCloud:
    """A time-varying drift: step ``t`` moves the map by ``shifts[t-1] = (dx, dy)`` whole cells (eq. 1 with a
    current that changes over time); the map sequence is ``histogram(t)``, and each element keeps its identity,
    so "counted once" stays defined.  Steps beyond the sequence are refused."""
    s = np.asarray(shifts, dtype=float)
    if s.ndim != 2 or s.shape[1] != 2 or s.shape[0] < 1 or not np.isfinite(s).all() or (s != np.round(s)).any():
        raise InputError("drift.sequence", f"shape {s.shape}", "must be a list of [dx, dy] whole-cell shifts per step")
    ny, nx = prior.shape
    cells = np.flatnonzero(prior.ravel() > 0)
    iy, ix = np.divmod(cells, nx)
    off = np.vstack([np.zeros((1, 2)), np.cumsum(s, axis=0)])          # (T, 2) cumulative shift at step t
    x = (ix[None, :] + 0.5 + off[:, [0]]) * cell_size
    y = (iy[None, :] + 0.5 + off[:, [1]]) * cell_size
    return ParticleCloud(x, y, prior.ravel()[cells].astype(float), group=False)


# -- files --------------------------------------------------------------------------------------------------

def read_particles(path: str | os.PathLike, geo=None) -> ParticleCloud:
    """A particle file: ``.csv`` or NetCDF (``.nc``), by suffix; see the module docstring."""
    from .. import validate

    p = validate.input_file("particles", path, "particle file (.csv or .nc)")
    if p.suffix.lower() == ".csv":
        return _read_csv(p, geo)
    if p.suffix.lower() in (".nc", ".nc4", ".netcdf"):
        return _read_netcdf(p, geo)
    raise InputError("particles", str(p), "must end in .csv or .nc")


def _read_csv(p: Path, geo) -> ParticleCloud:
    try:
        return _parse_csv(p, geo)
    except UnicodeDecodeError as exc:
        raise InputError("particles", str(p), f"is not UTF-8 text (byte {exc.start}); save it as UTF-8") from None
    except csv.Error as exc:
        raise InputError("particles", str(p), f"is not a readable CSV file ({exc})") from None


def _parse_csv(p: Path, geo) -> ParticleCloud:
    # utf-8-sig: a UTF-8 file with a byte-order mark (as Excel writes) reads as plain UTF-8
    with p.open(newline="", encoding="utf-8-sig") as fh:
        reader = csv.DictReader(fh)
        cols = set(reader.fieldnames or ())
        if "particle" not in cols or not ({"time", "time_s"} & cols):
            raise InputError("particles", str(p), "needs the columns particle, time (or time_s), x, y or lat, lon")
        geographic = {"lat", "lon"} <= cols
        if not geographic and not {"x", "y"} <= cols:
            raise InputError("particles", str(p), "needs x, y (model units) or lat, lon (degrees) columns")
        if geographic and geo is None:
            raise InputError("particles", str(p), "has lat, lon: the instance needs a geo section (origin, cell_size_m)")
        rows = []
        wrote_weight = False                   # some row writes a weight (an all-NaN column is not "no weights")
        for i, r in enumerate(reader, 2):
            try:
                pid = r["particle"].strip()
                t = _step(r["time"] if "time" in cols else r["time_s"], "time" not in cols, geo, i)
                a, b = (float(r["lon"]), float(r["lat"])) if geographic else (float(r["x"]), float(r["y"]))
                w = float(r["weight"]) if "weight" in cols and r["weight"] not in ("", None) else math.nan
                wrote_weight = wrote_weight or ("weight" in cols and bool((r["weight"] or "").strip()))
            except InputError:
                raise
            except (TypeError, ValueError, KeyError, AttributeError):
                # AttributeError: a row shorter than the header (csv gives None for its missing fields)
                raise InputError("particles", f"{p.name} line {i}", "has a missing or non-numeric value") from None
            rows.append((pid, t, a, b, w))
    if not rows:
        raise InputError("particles", str(p), "has no particle rows")
    ids = sorted({r[0] for r in rows}, key=lambda s: (0, int(s), "") if s.lstrip("-").isdigit() else (1, 0, s))
    index = {pid: j for j, pid in enumerate(ids)}
    T = max(r[1] for r in rows) + 1
    if T * len(ids) > MAX_PARTICLE_STEPS:
        raise InputError("particles", str(p), f"{len(ids)} particles x {T} steps is more than {MAX_PARTICLE_STEPS}")
    A = np.full((T, len(ids)), np.nan)
    B = np.full((T, len(ids)), np.nan)
    W = np.full(len(ids), np.nan)
    seen = np.zeros((T, len(ids)), dtype=bool)
    for line, (pid, t, a, b, w) in enumerate(rows, 2):
        j = index[pid]
        if seen[t, j]:
            raise InputError("particles", f"{p.name} line {line}", f"repeats particle {pid!r} at step {t}")
        seen[t, j] = True
        if math.isinf(a) or math.isinf(b):
            raise InputError("particles", f"{p.name} line {line}", "has an infinite position (NaN marks inactive)")
        A[t, j], B[t, j] = a, b
        if not math.isnan(w):
            if not math.isnan(W[j]) and W[j] != w:
                raise InputError("particles.weight", pid, "a particle's weight must be the same on every row")
            W[j] = w
    if np.isnan(W).all() and wrote_weight:
        raise InputError("particles.weight", "all NaN", "the weight column has no number; leave it out for equal weights")
    W = _weights(W)
    if geographic:
        ok = np.isfinite(A)
        X, Y = np.full_like(A, np.nan), np.full_like(B, np.nan)
        X[ok], Y[ok] = geo.from_lonlat(A[ok], B[ok])
        return ParticleCloud(X, Y, W)
    return ParticleCloud(A, B, W)


def _step(value: str, seconds: bool, geo, line: int) -> int:
    v = float(value)
    if not math.isfinite(v):
        raise InputError("particles.time", value, "must be a finite whole number of steps >= 0")
    if seconds:
        if geo is None:
            raise InputError("particles", f"line {line}", "time_s needs the instance's geo.step_seconds")
        v = v / geo.step_seconds
    k = round(v)
    if abs(v - k) > 1e-6 or k < 0:
        raise InputError("particles.time", value, "must be a whole number of steps >= 0"
                         + (f" (a multiple of {geo.step_seconds:g} s)" if seconds else ""))
    return int(k)


def _weights(W: np.ndarray) -> np.ndarray:
    if np.isnan(W).all():
        return np.full(W.size, 1.0 / W.size)
    if np.isnan(W).any():
        raise InputError("particles.weight", "some missing", "give a weight for every particle or for none")
    return W


def _read_netcdf(p: Path, geo) -> ParticleCloud:
    import xarray as xr

    if geo is None:
        raise InputError("particles", str(p), "a NetCDF cloud is in lon/lat: the instance needs a geo section")
    try:
        ds = xr.open_dataset(p)
    except Exception as exc:      # xarray raises many kinds on a bad file
        raise InputError("particles", str(p), f"cannot be read as NetCDF ({type(exc).__name__}: {exc})") from None
    with ds:
        for v in ("lon", "lat"):
            if v not in ds:
                raise InputError("particles", str(p), f"has no variable {v!r} (OpenDrift writes lon, lat)")
        lon = ds["lon"].transpose("time", ...).values.astype(float)
        lat = ds["lat"].transpose("time", ...).values.astype(float)
        if lon.ndim != 2:
            raise InputError("particles", str(p), "lon and lat must be (trajectory, time)")
        if lon.size > MAX_PARTICLE_STEPS:
            raise InputError("particles", str(p), f"{lon.size} particle steps is more than {MAX_PARTICLE_STEPS}")
        times = ds["time"].values
        if np.issubdtype(times.dtype, np.datetime64):
            secs = (times - times[0]) / np.timedelta64(1, "s")
        else:
            secs = np.asarray(times, dtype=float) - float(times[0])
        steps = secs / geo.step_seconds
        if np.abs(steps - np.round(steps)).max(initial=0) > 1e-6 or (np.diff(np.round(steps)) != 1).any():
            raise InputError("particles.time", str(p), f"the file's times must be every {geo.step_seconds:g} s "
                                                        "(the instance's step)")
        W = ds["weight"].values.astype(float) if "weight" in ds else np.full(lon.shape[1], np.nan)
    lon[~np.isfinite(lat)] = np.nan
    ok = np.isfinite(lon)
    X, Y = np.full_like(lon, np.nan), np.full_like(lat, np.nan)
    X[ok], Y[ok] = geo.from_lonlat(lon[ok], lat[ok])
    return ParticleCloud(X, Y, _weights(W))
