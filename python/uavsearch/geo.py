"""Search areas from GeoJSON (not in the paper): a boundary and no-fly zones
given in longitude and latitude (WGS 84, as RFC 7946 requires), projected to
the local metres a scenario's ``[area]`` and ``[[no_fly]]`` take.

The features:

- each is a ``Polygon`` or a ``MultiPolygon``, with ``properties.role`` either
  ``"boundary"`` or ``"no_fly"``; a file with one feature and no role takes it
  as the boundary;
- exactly one boundary polygon; its holes (interior rings) become no-fly zones,
  as does every polygon of a ``"no_fly"`` feature (which may have no holes).

The projection is azimuthal equidistant (pyproj, ``+proj=aeqd``) centred on
the middle of the boundary's longitude/latitude box, then shifted so that the
boundary's south-west corner of its bounding box is (0, 0): x east, y north,
metres. Distances from the centre are exact and, across an area of tens of
kilometres, other distances are off by far less than a mission cell
(docs/assumptions.md, "Areas from GeoJSON"). The area's width and height are
the boundary's extent rounded up to whole mission cells (``l_u``).

    uavsearch scenario from-geojson coast.geojson --out area.toml
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any

import numpy as np

from ._core import ScenarioError
from .errors import MissingExtraError
from .scenario import Scenario, UniformPrior, toml_text

ROLES = ("boundary", "no_fly")


def _crs(lon0: float, lat0: float) -> str:
    """The local projection: azimuthal equidistant centred on (lon0, lat0), metres."""
    return f"+proj=aeqd +lat_0={lat0!r} +lon_0={lon0!r} +datum=WGS84 +units=m +no_defs"


def _transformer(lon0: float, lat0: float):
    try:
        from pyproj import Transformer
    except ImportError:
        raise MissingExtraError("GeoJSON areas need pyproj: pip install 'uavsearch[geo]'") from None
    return Transformer.from_crs("EPSG:4326", _crs(lon0, lat0), always_xy=True)


def _ring(coords: Any, where: str) -> list[tuple[float, float]]:
    """A linear ring's (lon, lat) vertices, checked, without the closing repeat."""
    if not isinstance(coords, list) or len(coords) < 4:
        raise ScenarioError(f"{where}: a linear ring needs at least 4 positions (the first repeated at the end)")
    out = []
    for i, p in enumerate(coords):
        if not isinstance(p, list) or len(p) < 2 or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                             for v in p[:2]):
            raise ScenarioError(f"{where}[{i}]: a position must be [longitude, latitude] numbers (got {json.dumps(p)[:60]})")
        try:
            lon, lat = float(p[0]), float(p[1])
        except OverflowError:  # an integer too large for a float (10**400)
            raise ScenarioError(f"{where}[{i}]: {json.dumps(p)[:60]} is out of range: longitude in [-180, 180] and "
                                "latitude in [-90, 90] degrees") from None
        if not (math.isfinite(lon) and -180.0 <= lon <= 180.0):
            raise ScenarioError(f"{where}[{i}]: longitude {lon} is out of range: must be in [-180, 180] degrees")
        if not (math.isfinite(lat) and -90.0 <= lat <= 90.0):
            raise ScenarioError(f"{where}[{i}]: latitude {lat} is out of range: must be in [-90, 90] degrees")
        out.append((lon, lat))
    if out[0] == out[-1]:
        out.pop()
    return out


def _polygons(geometry: Any, where: str) -> list[list[list[tuple[float, float]]]]:
    """The polygons of a Polygon or MultiPolygon geometry, each a list of rings."""
    if not isinstance(geometry, dict) or geometry.get("type") not in ("Polygon", "MultiPolygon"):
        got = geometry.get("type") if isinstance(geometry, dict) else type(geometry).__name__
        raise ScenarioError(f"{where}: must be a Polygon or a MultiPolygon (got {got})")
    coords = geometry.get("coordinates")
    polys = [coords] if geometry["type"] == "Polygon" else coords
    if not isinstance(polys, list) or not polys:
        raise ScenarioError(f"{where}.coordinates: no polygon")
    out = []
    for k, poly in enumerate(polys):
        base = f"{where}.coordinates" + ("" if geometry["type"] == "Polygon" else f"[{k}]")
        if not isinstance(poly, list) or not poly:
            raise ScenarioError(f"{base}: a polygon needs at least its outer ring")
        out.append([_ring(r, f"{base}[{j}]") for j, r in enumerate(poly)])
    return out


def _features(doc: Any) -> list[tuple[str, list, str]]:
    """(role, polygons, where) of each feature."""
    if not isinstance(doc, dict):
        raise ScenarioError("GeoJSON: the top level must be an object (a FeatureCollection or a Feature)")
    if doc.get("type") == "FeatureCollection":
        feats = doc.get("features")
        if not isinstance(feats, list) or not feats:
            raise ScenarioError("features: a FeatureCollection with no feature")
        named = [(f, f"features[{i}]") for i, f in enumerate(feats)]
    elif doc.get("type") == "Feature":
        named = [(doc, "feature")]
    else:
        raise ScenarioError(f"GeoJSON type {doc.get('type')!r}: must be a FeatureCollection or a Feature")
    out = []
    for f, where in named:
        if not isinstance(f, dict) or f.get("type") != "Feature":
            raise ScenarioError(f"{where}: must be a Feature")
        props = f.get("properties")
        if props is not None and not isinstance(props, dict):
            raise ScenarioError(f"{where}.properties: must be an object or null (got {type(props).__name__}: "
                                f"{json.dumps(props)[:60]})")
        role = (props or {}).get("role")
        if role is None and len(named) == 1:
            role = "boundary"
        if role not in ROLES:
            raise ScenarioError(f"{where}.properties.role = {json.dumps(role)} is out of range: must be one of "
                                f"{', '.join(ROLES)}")
        out.append((role, _polygons(f.get("geometry"), f"{where}.geometry"), where))
    return out


def area_from_geojson(source: str | Path | dict[str, Any], l_u: float | None = None) -> dict[str, Any]:
    """The ``area`` (width, height, l_u, boundary) and ``no_fly`` values of a
    scenario, in metres, from a GeoJSON file (or its parsed object), and the
    projection used (``origin``: the lon/lat of (0, 0); ``crs``). Merge them
    into a scenario: ``Scenario(area=..., no_fly=..., uavs=..., targets=...)``.
    ``l_u`` defaults to the scenario default's mission cell."""
    if l_u is None:
        from .scenario import AreaParams

        l_u = AreaParams().l_u
    if not (isinstance(l_u, (int, float)) and not isinstance(l_u, bool) and 0 < l_u < 1e12 and math.isfinite(l_u)):
        raise ScenarioError(f"l_u = {str(l_u)[:40]} is out of range: must be a positive number of metres")
    if not isinstance(source, (str, Path)):
        doc = source  # already parsed
    else:
        from .files import LIMITS, read_text

        path = Path(source)
        text = read_text(path, LIMITS["geojson"], "GeoJSON file", ScenarioError)
        try:
            doc = json.loads(text, parse_constant=_no_constant)
        except (json.JSONDecodeError, ValueError) as e:
            raise ScenarioError(f"{path}: not valid JSON ({e})") from None
    feats = _features(doc)
    bounds = [(p, w) for role, polys, w in feats if role == "boundary" for p in polys]
    if len(bounds) != 1:
        raise ScenarioError(f"GeoJSON: needs exactly one boundary polygon (got {len(bounds)}; "
                            "mark the others properties.role = \"no_fly\")")
    (outer, *holes), boundary_place = bounds[0]
    zones = list(holes)
    zone_places = [f"{boundary_place}.geometry: hole {i + 1} of the boundary" for i in range(len(holes))]
    for role, polys, where in feats:
        for k, poly in enumerate(polys if role == "no_fly" else ()):
            if len(poly) > 1:
                raise ScenarioError(f"{where}.geometry: a no-fly polygon with holes is not supported (give the "
                                    "flyable holes as separate areas, or drop them)")
            zones.append(poly[0])
            zone_places.append(f"{where}.geometry" + (f" (polygon {k})" if len(polys) > 1 else ""))
    outer, zones = _unwrap(outer, zones)
    lons, lats = [p[0] for p in outer], [p[1] for p in outer]
    lon0, lat0 = (min(lons) + max(lons)) / 2, (min(lats) + max(lats)) / 2
    lon0 = (lon0 + 180.0) % 360.0 - 180.0
    tr = _transformer(lon0, lat0)

    def project(ring):
        xs, ys = tr.transform([p[0] for p in ring], [p[1] for p in ring])
        return list(zip(xs, ys))

    b = project(outer)
    x0, y0 = min(p[0] for p in b), min(p[1] for p in b)

    def local(ring):
        return [[round(x - x0, 2), round(y - y0, 2)] for x, y in ring]

    boundary = local(b)
    width = max(1, math.ceil(max(p[0] for p in boundary) / l_u)) * float(l_u)
    height = max(1, math.ceil(max(p[1] for p in boundary) / l_u)) * float(l_u)
    origin = tr.transform(x0, y0, direction="INVERSE")
    origin = [round((origin[0] + 180.0) % 360.0 - 180.0, 9), round(origin[1], 9)]
    geo = {"centre": [lon0, lat0], "origin": origin}  # area.geo: replays map the metres back to lon/lat
    values = {"area": {"width": width, "height": height, "l_u": float(l_u), "boundary": boundary, "geo": geo},
              "no_fly": [{"polygon": local(project(z))} for z in zones],
              "origin": origin, "crs": _crs(lon0, lat0)}
    _check_loads(values, bounds[0][1], zone_places)
    return values


def _no_constant(name: str):
    raise ValueError(f"{name} is not a JSON number")


def _unwrap(outer, zones):
    """Longitudes of an area that crosses the antimeridian (180 degrees) made
    continuous: where the boundary spans more than 180 degrees of longitude,
    negative longitudes get 360 added (so 179.99 and -179.99 are 0.02 apart).
    An area that still spans more than 180 degrees is refused."""
    def span(ring):
        return max(p[0] for p in ring) - min(p[0] for p in ring)

    if span(outer) > 180.0:
        shift = lambda ring: [(lon + 360.0 if lon < 0 else lon, lat) for lon, lat in ring]  # noqa: E731
        outer, zones = shift(outer), [shift(z) for z in zones]
        if span(outer) > 180.0:
            raise ScenarioError("GeoJSON: the boundary spans more than 180 degrees of longitude (even across the "
                                "antimeridian): a search area must be smaller than half the globe")
    return outer, zones


def _check_loads(values: dict[str, Any], boundary_place: str, zone_places: list[str]) -> None:
    """Refuse an area that a scenario would refuse (a ring that crosses itself,
    a zone outside the boundary, a degenerate ring, too many vertices, no
    free cell), naming its place in the GeoJSON: the TOML written always loads."""
    a = values["area"]
    probe = [[a["l_u"] / 2, a["l_u"] / 2]]  # any start: only the area's and the zones' errors count here
    try:
        Scenario(area=a, no_fly=values["no_fly"], uavs=probe, targets=[UniformPrior()])
    except ScenarioError as e:
        msg = str(e)
        m = re.match(r"no_fly\[(\d+)\]", msg)
        if m and int(m.group(1)) < len(zone_places):
            raise ScenarioError(f"{zone_places[int(m.group(1))]}: {msg}") from None
        if msg.startswith(("area", "no_fly")):
            raise ScenarioError(f"{boundary_place} (the boundary): {msg}") from None


def lon_lat(geo, x, y):
    """Longitude and latitude (degrees, WGS 84) of an area's points (x, y),
    metres, through its geographic reference ``area.geo`` (a GeoRef or a dict)."""
    centre, origin = (geo.centre, geo.origin) if hasattr(geo, "centre") else (geo["centre"], geo["origin"])
    tr = _transformer(*centre)
    x0, y0 = tr.transform(*origin)
    lon, lat = tr.transform(np.asarray(x, dtype=float) + x0, np.asarray(y, dtype=float) + y0, direction="INVERSE")
    return np.asarray(lon), np.asarray(lat)


def to_toml(values: dict[str, Any], source: str = "") -> str:
    """The ``[area]`` and ``[[no_fly]]`` tables of :func:`area_from_geojson`, as
    TOML to paste into a scenario file (it still needs uavs and targets),
    written by a TOML library; the source and the projection are comments."""
    return toml_text({"area": values["area"], "no_fly": values["no_fly"]},
                     [f"From {source or 'GeoJSON'}: x east, y north, metres from lon/lat "
                      f"{values['origin'][0]}, {values['origin'][1]}", f"projection: {values['crs']}"])
