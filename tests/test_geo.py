"""Areas from GeoJSON (uavsearch.geo): the projection against pyproj's
geodesics, holes and no-fly features as zones, the scenario built from them,
and bad files refused with the field named."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pyproj = pytest.importorskip("pyproj")

import uavsearch as us  # noqa: E402
from uavsearch.cli import main  # noqa: E402
from uavsearch.geo import area_from_geojson, to_toml  # noqa: E402

GEOD = pyproj.Geod(ellps="WGS84")


def ring_around(lon0, lat0, radii, start=0.0):
    """A star-shaped ring of geodesic radii (metres) around (lon0, lat0), closed."""
    n = len(radii)
    pts = []
    for k, r in enumerate(radii):
        lon, lat, _ = GEOD.fwd(lon0, lat0, start + 360.0 * k / n, r)
        pts.append([lon, lat])
    return pts + [pts[0]]


def feature(rings, role=None, kind="Polygon"):
    props = {} if role is None else {"role": role}
    coords = rings if kind == "Polygon" else [rings]
    return {"type": "Feature", "properties": props, "geometry": {"type": kind, "coordinates": coords}}


def collection(*features):
    return {"type": "FeatureCollection", "features": list(features)}


def test_a_square_kilometre_projects_to_its_geodesic_sides():
    # A geodesic square of 2 km sides at 60 N: the projected sides are 2 km
    # within a centimetre, and the area is whole mission cells around it.
    lon0, lat0 = 24.9, 60.2
    corners = ring_around(lon0, lat0, [math.sqrt(2) * 1000.0] * 4, start=45.0)
    v = area_from_geojson(collection(feature([corners])))
    b = np.array(v["area"]["boundary"])
    assert b.shape == (4, 2)
    for i in range(4):
        (lo1, la1), (lo2, la2) = corners[i], corners[i + 1]
        geodesic = GEOD.inv(lo1, la1, lo2, la2)[2]
        assert abs(np.linalg.norm(b[(i + 1) % 4] - b[i]) - geodesic) < 0.02
    assert b.min(axis=0).tolist() == [0.0, 0.0]
    assert v["area"]["width"] == 2000.0 and v["area"]["height"] == 2000.0
    assert v["area"]["l_u"] == us.AreaParams().l_u


@settings(max_examples=40, deadline=None)
@given(lon0=st.floats(-179.0, 179.0), lat0=st.floats(-80.0, 80.0),
       radii=st.lists(st.floats(300.0, 15_000.0), min_size=3, max_size=12),
       start=st.floats(0.0, 360.0), l_u=st.sampled_from([50.0, 100.0, 200.0]))
def test_every_boundary_lands_inside_its_area_and_inverts_to_its_lon_lat(lon0, lat0, radii, start, l_u):
    ring = ring_around(lon0, lat0, radii, start)
    v = area_from_geojson(collection(feature([ring])), l_u=l_u)
    a = v["area"]
    b = np.array(a["boundary"])
    assert len(b) == len(radii)
    assert (b >= 0).all() and (b[:, 0] <= a["width"]).all() and (b[:, 1] <= a["height"]).all()
    assert a["width"] % l_u == 0 and a["height"] % l_u == 0
    assert a["width"] - b[:, 0].max() < l_u and a["height"] - b[:, 1].max() < l_u
    # Back to lon/lat through the recorded projection and origin.
    tr = pyproj.Transformer.from_crs("EPSG:4326", v["crs"], always_xy=True)
    x0, y0 = tr.transform(*v["origin"])
    lon, lat = tr.transform(b[:, 0] + x0, b[:, 1] + y0, direction="INVERSE")
    want = np.array(ring[:-1])
    assert np.allclose(lon, want[:, 0], atol=1e-6) and np.allclose(lat, want[:, 1], atol=1e-6)


def test_holes_and_no_fly_features_become_zones_and_the_scenario_masks_them(tmp_path):
    lon0, lat0 = 10.0, 45.0
    outer = ring_around(lon0, lat0, [2500.0] * 6)
    hole = ring_around(lon0, lat0, [400.0] * 4)[::-1]
    east, _, _ = GEOD.fwd(lon0, lat0, 90.0, 1500.0)
    airfield = ring_around(east, lat0, [300.0] * 4, start=45.0)
    v = area_from_geojson(collection(feature([outer, hole], "boundary"), feature([airfield], "no_fly", "MultiPolygon")))
    assert len(v["no_fly"]) == 2
    s = us.Scenario(area=v["area"], no_fly=v["no_fly"], uavs=[[v["area"]["width"] / 2, 300.0]],
                    targets=[{"kind": "uniform"}])
    mask = us.World(s, seed=0).free_mask
    l_u = s.area.l_u
    for zone in v["no_fly"]:
        cx, cy = np.mean(zone["polygon"], axis=0)
        assert not mask[int(cy // l_u), int(cx // l_u)]
    assert mask[int(300.0 // l_u), int(v["area"]["width"] / 2 // l_u)]
    # The TOML the CLI writes is the same values.
    path = tmp_path / "area.geojson"
    path.write_text(json.dumps(collection(feature([outer, hole], "boundary"), feature([airfield], "no_fly"))))
    assert main(["scenario", "from-geojson", str(path), "--out", str(tmp_path / "area.toml")]) == 0
    text = (tmp_path / "area.toml").read_text()
    assert text == to_toml(area_from_geojson(path), source=path.name)
    full = tmp_path / "full.toml"
    full.write_text(f'name = "geo"\nuavs = [[{v["area"]["width"] / 2}, 300.0]]\n\n{text}\n'
                    '[[targets]]\nkind = "uniform"\n')
    t = us.load_scenario(full)
    assert [list(p) for p in t.area.boundary] == v["area"]["boundary"]
    assert [[list(p) for p in z.polygon] for z in t.no_fly] == [z["polygon"] for z in v["no_fly"]]


OK_RING = ring_around(10.0, 45.0, [1000.0] * 4)


@pytest.mark.parametrize("doc,match", [
    ([1, 2], "top level must be an object"),
    ({"type": "Point"}, "must be a FeatureCollection or a Feature"),
    (collection(), "no feature"),
    (collection({"type": "Feature", "properties": {}, "geometry": {"type": "Point", "coordinates": [1, 2]}}),
     r"features\[0\].geometry: must be a Polygon or a MultiPolygon \(got Point\)"),
    (collection(feature([OK_RING], "boundary"), feature([OK_RING], "lake")),
     r"features\[1\].properties.role = \"lake\" is out of range"),
    (collection(feature([OK_RING], "no_fly")), "exactly one boundary polygon \\(got 0"),
    (collection(feature([OK_RING], "boundary"), feature([OK_RING], "boundary")), "exactly one boundary polygon \\(got 2"),
    (collection(feature([[[10.0, 95.0], [10.1, 45.0], [10.0, 45.1], [10.0, 95.0]]])),
     r"features\[0\].geometry.coordinates\[0\]\[0\]: latitude 95.0 is out of range"),
    (collection(feature([[[200.0, 45.0], [10.1, 45.0], [10.0, 45.1], [200.0, 45.0]]])), "longitude 200.0 is out of range"),
    (collection(feature([[[10.0, 45.0], [10.1, 45.0], [10.0, 45.0]]])), "at least 4 positions"),
    (collection(feature([[[10.0, "x"], [10.1, 45.0], [10.0, 45.1], [10.0, 45.0]]])), "must be \\[longitude, latitude\\]"),
    (collection(feature([OK_RING], "boundary"), feature([OK_RING, OK_RING], "no_fly")), "with holes is not supported"),
])
def test_bad_geojson_is_refused_naming_the_field(doc, match):
    with pytest.raises(us.ScenarioError, match=match):
        area_from_geojson(doc)


def test_the_command_line_gives_one_line_and_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.geojson"
    bad.write_text("{not json")
    assert main(["scenario", "from-geojson", str(bad)]) == 2
    assert main(["scenario", "from-geojson", str(tmp_path / "missing.geojson")]) == 2
    good = tmp_path / "good.geojson"
    good.write_text(json.dumps(collection(feature([OK_RING]))))
    assert main(["scenario", "from-geojson", str(good), "--out", str(tmp_path / "x.png")]) == 2
    assert main(["scenario", "from-geojson", str(good), "--l-u", "-5"]) == 2
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(lines) == 4 and all(ln.startswith("error:") for ln in lines), lines
    assert main(["scenario", "from-geojson", str(good)]) == 0
    assert "[area]" in capsys.readouterr().out


def test_the_area_keeps_its_geographic_reference(tmp_path):
    """area.geo (from from-geojson) survives TOML and the record; a plain area's JSON, and so its hash, has no geo."""
    from uavsearch.provenance import scenario_hash

    assert "geo" not in json.loads(us.Scenario.paper().to_json())["area"]
    assert "geo" not in us.Scenario.paper().to_toml()
    assert scenario_hash(us.Scenario.paper().to_json()) == scenario_hash(json.loads(us._core.paper_scenario_json()))
    v = area_from_geojson(collection(feature([OK_RING])))
    lon0, lat0 = v["area"]["geo"]["centre"]
    assert v["area"]["geo"]["origin"] == v["origin"] and f"+lat_0={lat0!r} +lon_0={lon0!r}" in v["crs"]
    path = tmp_path / "area.toml"
    path.write_text(f'uavs = [[500.0, 500.0]]\n\n{to_toml(v)}\n[[targets]]\nkind = "uniform"\n')
    s = us.load_scenario(path)
    assert s.area.geo == us.GeoRef(**v["area"]["geo"])
    again = tmp_path / "again.toml"
    again.write_text(s.to_toml())
    assert us.load_scenario(again).area.geo == s.area.geo


@pytest.mark.parametrize("geo,field", [({"centre": [10.0, 95.0], "origin": [10.0, 45.0]}, r"area.geo.centre\[1\] = 95"),
                                       ({"centre": [10.0, 45.0], "origin": [-181.0, 45.0]}, r"area.geo.origin\[0\] = -181")])
def test_a_geographic_reference_out_of_range_is_refused(geo, field):
    with pytest.raises(us.ScenarioError, match=field):
        us.Scenario(area={"geo": geo})
