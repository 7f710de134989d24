"""Missions out as GeoJSON (``uavsearch replay REC.npz --geojson FILE``): the
area (its boundary and no-fly zones, as ``scenario from-geojson`` reads them),
each UAV's path, each target's true path, the finds and the false locks of
every record given.

An area with a geographic reference (``area.geo``, areas from GeoJSON) is
written in longitude and latitude (WGS 84), as RFC 7946 requires. Any other
area is written in its own metres (x east, y north from its south-west
corner); GeoJSON has no way to say so, so the file says it in a foreign
member, ``"uavsearch": {"coordinates": "..."}`` (a GIS would place such a
file near longitude 0, latitude 0).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .html import label_of
from .record import as_record

METRES = ("metres of the scenario's area, x east and y north from its south-west corner (0, 0); "
          "not longitude and latitude: this area has no geographic reference (area.geo)")
LON_LAT = "longitude and latitude, degrees, WGS 84 (RFC 7946)"


def _ring(points) -> list:
    """A closed ring, counterclockwise (RFC 7946's right-hand rule for an outer ring)."""
    pts = [list(map(float, p)) for p in points]
    if pts and pts[0] == pts[-1]:
        pts.pop()
    area = sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(pts, pts[1:] + pts[:1]))
    if area < 0:
        pts.reverse()
    return pts + pts[:1]


class _Coords:
    """Metres to the file's coordinates: lon/lat through area.geo, or metres kept."""

    def __init__(self, geo):
        self.geo = geo

    def __call__(self, xy) -> list:
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        if self.geo is None:
            return np.round(xy, 1).tolist()
        from ..geo import lon_lat

        lon, lat = lon_lat(self.geo, xy[:, 0], xy[:, 1])
        return np.round(np.stack([lon, lat], axis=1), 8).tolist()


def _feature(geometry_type: str, coordinates, **properties) -> dict:
    return {"type": "Feature", "geometry": {"type": geometry_type, "coordinates": coordinates},
            "properties": properties}


def to_geojson(records) -> dict:
    """A FeatureCollection of the area and of each record's paths, finds and false locks."""
    recs = [as_record(r) for r in records]
    s = recs[0].scenario
    geo = s.area.geo.model_dump() if s.area.geo is not None else None
    to = _Coords(geo)
    a = s.area
    outer = a.boundary or ((0.0, 0.0), (a.width, 0.0), (a.width, a.height), (0.0, a.height))
    feats = [_feature("Polygon", [to(_ring(outer))], role="boundary", scenario=recs[0].meta["scenario_name"])]
    feats += [_feature("Polygon", [to(_ring(z.polygon))], role="no_fly") for z in s.no_fly]
    for i, rec in enumerate(recs):
        who = {"record": label_of(rec, i, recs), "method": rec.method, "seed": rec.seed}
        xy = rec.uav_xy()
        for u in range(xy.shape[1]):
            feats.append(_feature("LineString", to(xy[:, u]), kind="uav_path", uav=u, steps=rec.steps_run, **who))
        for t in range(rec["targets"].shape[1]):
            feats.append(_feature("LineString", to(rec["targets"][:, t]), kind="target_path", target=t, **who))
        for t, f in enumerate(rec.found_step):
            if f is not None:
                feats.append(_feature("Point", to(rec["targets"][rec.index(f), t])[0], kind="find", target=t, step=f,
                                      **who))
        locks = rec["false_locks"]
        for frame, u in zip(*np.nonzero(locks >= 0)):
            feats.append(_feature("Point", to(rec.cell_xy(locks[frame, u]))[0], kind="false_lock", uav=int(u),
                                  step=int(rec["step"][frame]), **who))
    return {"type": "FeatureCollection",
            "uavsearch": {"coordinates": LON_LAT if geo else METRES, "scenario": recs[0].meta["scenario_name"],
                          **({"geo": geo} if geo else {}),
                          "records": [label_of(r, i, recs) for i, r in enumerate(recs)]},
            "features": feats}


def write_geojson(records, path: str | Path) -> Path:
    """Write :func:`to_geojson` to ``path``; returns it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(to_geojson(records), separators=(",", ":")) + "\n", encoding="utf-8")
    return path
