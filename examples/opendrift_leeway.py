"""Drift a life raft with OpenDrift's Leeway model, then plan the search over its particles.

Optional: needs ``pip install opendrift`` (not one of uavsearch's dependencies). No ocean or wind
data are downloaded: the wind and the current are constant (OpenDrift's fallback values) and land is
switched off, so it runs offline.  Then uavsearch reads OpenDrift's NetCDF as the target model,
plans K steps over the particles and writes a QGroundControl plan and an offline HTML map.

    python examples/opendrift_leeway.py OUTDIR [-K 10]
"""

from __future__ import annotations

import argparse
import json
from datetime import datetime, timedelta
from pathlib import Path

ORIGIN = (54.18, 7.88)          # south-west corner of the search area
LKP = (54.189, 7.893)           # last known position of the raft
STEP_S = 20.0


def drift(outfile: Path, number: int = 300, minutes: int = 15, seed: int = 0) -> Path:
    import numpy as np
    from opendrift.models.leeway import Leeway

    np.random.seed(seed)                                   # OpenDrift draws from numpy's global generator
    o = Leeway(loglevel=50)
    o.set_config("general:use_auto_landmask", False)      # open sea: no land data needed
    for var, value in {"x_wind": 6.0, "y_wind": 6.0, "x_sea_water_velocity": 0.25, "y_sea_water_velocity": 0.0,
                       "land_binary_mask": 0}.items():
        o.set_config(f"environment:fallback:{var}", value)
    o.seed_elements(lon=LKP[1], lat=LKP[0], radius=250, number=number, time=datetime(2026, 6, 1, 12),
                    object_type=26)                       # a life raft, no ballast
    o.run(duration=timedelta(minutes=minutes), time_step=STEP_S, time_step_output=STEP_S, outfile=str(outfile))
    return outfile


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("outdir")
    ap.add_argument("-K", type=int, default=10)
    args = ap.parse_args(argv)
    out = Path(args.outdir)
    out.mkdir(parents=True, exist_ok=True)
    nc = drift(out / "leeway.nc")
    instance = {"format": "uavsearch-instance", "version": 1, "name": "leeway-raft",
                "grid": {"nx": 48, "ny": 48, "cell_size": 1.0}, "particles": {"file": nc.name},
                "drift": {"dx": 0, "dy": 0}, "sensor": {"fov_radius": 2.5, "eta": 0.5},
                "platform": {"kind": "fixed-wing", "speed": 4.0, "relocation_speed": "inf"},
                "geo": {"origin": {"lat": ORIGIN[0], "lon": ORIGIN[1]}, "cell_size_m": 50.0, "step_seconds": STEP_S,
                        "altitude_m": 150.0}}
    (out / "instance.json").write_text(json.dumps(instance))
    from uavsearch.cli import main as uavsearch

    return uavsearch(["plan", "--instance", str(out / "instance.json"), "-K", str(args.K),
                      "--export", str(out / "search.plan"), "--html", str(out / "search.html")])


if __name__ == "__main__":
    raise SystemExit(main())
