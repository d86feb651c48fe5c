"""Make the small synthetic particle files the tests use (seeded: the same values every run).

A Leeway-like drift of a life raft (the model OpenDrift's Leeway implements, much simplified): 200
particles released around a last known position with a 250 m spread, each carried by a uniform current
(0.25 m/s to the east) plus a leeway of 3.5 % of a 9 m/s south-westerly wind, with a random divergence
angle of +-30 degrees per particle, and a random walk of 0.3 m/s.  Each step of 20 s is a geodesic
step on WGS 84 (pyproj.Geod.fwd).  Written as

* ``particles.csv``: particle, time_s, lat, lon (CSV, degrees);
* ``particles.nc``: OpenDrift's layout, ``lon(trajectory, time)``, ``lat(trajectory, time)`` as float32,
  ``time`` as datetime64, a global ``history`` attribute;
* ``particles-instance.json``: the instance they belong to (48 x 48 cells of 50 m, origin below).

    python tests/data/make_particles.py
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ORIGIN = (54.18, 7.88)             # south-west corner of the area (German Bight)
CELL_M, N_CELLS = 50.0, 48
STEP_S, STEPS, PARTICLES = 20.0, 41, 200
LKP_M = (900.0, 1000.0)            # last known position, metres east and north of the corner


def make(seed: int = 7):
    import pyproj

    rng = np.random.default_rng(seed)
    geod = pyproj.Geod(ellps="WGS84")
    aeqd = pyproj.Transformer.from_crs(
        pyproj.CRS.from_proj4(f"+proj=aeqd +lat_0={ORIGIN[0]} +lon_0={ORIGIN[1]} +datum=WGS84 +units=m"),
        "EPSG:4326", always_xy=True)
    x0 = LKP_M[0] + rng.normal(0, 250, PARTICLES)
    y0 = LKP_M[1] + rng.normal(0, 250, PARTICLES)
    lon, lat = np.empty((STEPS, PARTICLES)), np.empty((STEPS, PARTICLES))
    lon[0], lat[0] = aeqd.transform(x0, y0)
    wind_to = 45.0 + rng.uniform(-30, 30, PARTICLES)          # a SW wind blows towards the NE
    for t in range(1, STEPS):
        ve = 0.25 + 0.035 * 9.0 * np.sin(np.radians(wind_to)) + rng.normal(0, 0.3, PARTICLES)
        vn = 0.035 * 9.0 * np.cos(np.radians(wind_to)) + rng.normal(0, 0.3, PARTICLES)
        az = np.degrees(np.arctan2(ve, vn))
        dist = np.hypot(ve, vn) * STEP_S
        lon[t], lat[t], _ = geod.fwd(lon[t - 1], lat[t - 1], az, dist)
    return lon, lat


def write(out: Path = HERE) -> None:
    import xarray as xr

    lon, lat = make()
    with (out / "particles.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["particle", "time_s", "lat", "lon"])
        for p in range(PARTICLES):
            for t in range(STEPS):
                w.writerow([p, f"{t * STEP_S:g}", f"{lat[t, p]:.9f}", f"{lon[t, p]:.9f}"])
    times = np.datetime64("2026-06-01T12:00:00") + (np.arange(STEPS) * STEP_S).astype("timedelta64[s]")
    ds = xr.Dataset({"lon": (("trajectory", "time"), lon.T.astype(np.float32)),
                     "lat": (("trajectory", "time"), lat.T.astype(np.float32))},
                    coords={"trajectory": np.arange(PARTICLES), "time": times},
                    attrs={"history": "synthetic Leeway-like drift, tests/data/make_particles.py, seed 7"})
    ds.to_netcdf(out / "particles.nc", engine="netcdf4")
    instance = {
        "format": "uavsearch-instance", "version": 1, "name": "raft-german-bight",
        "grid": {"nx": N_CELLS, "ny": N_CELLS, "cell_size": 1.0},
        "particles": {"file": "particles.csv"},                 # the prior is the particles' map at step 0
        "drift": {"dx": 0, "dy": 0},
        "sensor": {"fov_radius": 2.5, "eta": 0.5},
        "platform": {"kind": "fixed-wing", "speed": 4.0, "relocation_speed": "inf"},
        "geo": {"origin": {"lat": ORIGIN[0], "lon": ORIGIN[1]}, "cell_size_m": CELL_M, "step_seconds": STEP_S,
                "altitude_m": 150.0},
        "meta": {"source": "tests/data/make_particles.py"},
    }
    (out / "particles-instance.json").write_text(json.dumps(instance))


if __name__ == "__main__":
    write()
