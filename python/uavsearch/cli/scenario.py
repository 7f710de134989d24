"""``uavsearch scenario list|show|from-geojson``: the presets, a scenario's
every value as TOML, and a search area with its no-fly zones from GeoJSON
(longitude, latitude) as the ``[area]`` and ``[[no_fly]]`` TOML of a scenario
(``uavsearch.geo``). Registered on the ``scenario`` group of ``uavsearch.cli``,
whose ``main`` maps every error to one line."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Optional

import typer

from .app import err, out, scenario_app
from .inputs import _output_file


@scenario_app.command("list")
def scenario_list():
    """The preset names."""
    from ..scenario import preset_names

    for n in preset_names():
        out.print(n)


@scenario_app.command("show")
def scenario_show(name: str = typer.Argument("paper", help="A preset name or a .toml file.")):
    """Every value of a scenario, as TOML you can copy and edit."""
    from .._core import check_resources
    from ..scenario import load_scenario

    s = load_scenario(name)
    check_resources(s.to_json())  # what a run would refuse (memory, a prior with no mass in the free cells) is refused here
    if s.planner.horizon is None:  # unset, so not among the values: say what it resolves to
        sys.stdout.write(f"# N_K = {s.horizon}: planner.horizon is unset (planner.horizon_flat on a flat initial map, "
                         "the paper's 20 otherwise); set it to choose N_K\n")
    if s.planner.warm_start == "auto":
        sys.stdout.write(f"# warm start = {s.warm_start}: planner.warm_start is auto (hold with a prior, off on a "
                         "flat initial map)\n")
    sys.stdout.write(s.to_toml())


@scenario_app.command("from-geojson")
def scenario_from_geojson(
    source: Path = typer.Argument(..., metavar="FILE.geojson", help="Polygon features with properties.role "
                                  "\"boundary\" (one) or \"no_fly\", in longitude and latitude."),
    l_u: Optional[float] = typer.Option(None, "--l-u", help="Mission cell side, metres (default: the scenario's)."),
    out_path: Optional[Path] = typer.Option(None, "--out", help="Write the TOML to FILE.toml (default: print it)."),
):
    """A GeoJSON area (lon/lat) as a scenario's area and no-fly TOML tables, in local metres (extra: geo)."""
    from ..geo import area_from_geojson, to_toml

    if out_path is not None:
        out_path = _output_file(out_path, "--out", ".toml", {".toml"}, "area.toml")
    text = to_toml(area_from_geojson(source, l_u=l_u), source=source.name)
    if out_path is None:
        sys.stdout.write(text)
    else:
        from ..files import write_text

        write_text(out_path, text)
        err.print(f"wrote {out_path}: add uavs and targets, then `uavsearch run {out_path}`")
