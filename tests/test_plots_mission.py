"""The Fig 11-style picture and Fig 8: figures returned, axes accepted, the last
step drawn by default, one colour scale per map row, legends inside the figure."""

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

import uavsearch as us
from uavsearch.plots.mission import MAPS, default_steps, plot_map, plot_mission
from uavsearch.replay import Record

FAST = {"planner.horizon": 6, "igafa.n_p": 12, "igafa.n_it": 6}


@pytest.fixture(scope="module")
def record(tmp_path_factory):
    path = tmp_path_factory.mktemp("plots") / "m.npz"
    us.run_mission(us.Scenario.paper(), "greedy", 1, steps=45, record_to=path)
    return Record.load(path)


def _inside(fig, artist) -> bool:
    FigureCanvasAgg(fig).draw()
    box = artist.get_window_extent()
    w, h = fig.bbox.width, fig.bbox.height
    return box.x0 >= 0 and box.y0 >= 0 and box.x1 <= w and box.y1 <= h


def test_default_steps_end_with_the_last_step(record):
    assert default_steps(record) == [1, 19, 40, 45]


def test_fig11_returns_a_figure_with_one_scale_per_row_and_a_legend(record, tmp_path):
    fig = plot_mission(record, tmp_path / "f.png")
    assert isinstance(fig, Figure) and (tmp_path / "f.png").stat().st_size > 50_000
    maps = [ax for ax in fig.axes if ax.images]
    assert len(maps) == 3 * 4
    # One colour scale per row, the same in every column, spanning the whole mission.
    for i, (key, _) in enumerate(MAPS):
        row = [ax for ax in maps if ax.get_title().startswith(dict(MAPS)[key])]
        assert len(row) == 4
        limits = {(ax.images[0].norm.vmin, ax.images[0].norm.vmax) for ax in row}
        assert limits == {record.map_range(key)} and record.map_range(key)[1] == float(record[key].max())
    assert [ax.get_title().split("k = ")[1] for ax in maps[:4]] == ["1", "19", "40", "45"]
    bars = [ax for ax in fig.axes if not ax.images]
    assert len(bars) == 3  # three colour bars, each saying what kind of scale it is
    assert [ax.get_ylabel().split("\n")[1] for ax in bars] == ["square root, over all steps", "linear, over all steps",
                                                                "linear, over all steps"]
    legend = fig.legends[0]
    labels = [t.get_text() for t in legend.get_texts()]
    assert {"UAV 0", "UAV 1", "UAV 2", "target, found", "target, not found", "false lock (so far)"} <= set(labels)
    assert _inside(fig, legend)


def test_fig11_draws_what_each_step_holds(record):
    fig = plot_mission(record, steps=[45])
    ax = fig.axes[0]
    heads = [l for l in ax.lines if l.get_marker() == "^"]
    np.testing.assert_allclose([[l.get_xdata()[0], l.get_ydata()[0]] for l in heads], record.uav_xy()[45])
    paths = [l for l in ax.lines if l.get_linestyle() == "-" and l.get_marker() == "None"]
    assert [len(l.get_xdata()) for l in paths] == [46, 46, 46]  # steps 0 to 45
    stars = [l for l in ax.lines if l.get_marker() == "*"]
    found = {tuple(xy) for l in stars if l.get_markerfacecolor() != "none" for xy in l.get_xydata()}
    unfound = {tuple(xy) for l in stars if l.get_markerfacecolor() == "none" for xy in l.get_xydata()}
    t = record["targets"][45]
    assert found == {tuple(t[j]) for j, f in enumerate(record.found_by(45)) if f}
    assert unfound == {tuple(t[j]) for j, f in enumerate(record.found_by(45)) if not f}


def test_plots_accept_axes(record):
    fig = Figure()
    axes = fig.subplots(3, 2)
    assert plot_mission(record, steps=[1, 45], axes=axes) is fig
    fig2 = Figure()
    ax = fig2.subplots()
    assert plot_map(record, 10, "certainty", ax=ax) is fig2 and ax.get_title().endswith("k = 10")
    with pytest.raises(ValueError, match="none of the steps"):
        plot_mission(record, steps=[500])


def test_fig11_from_an_in_memory_mission():
    r = us.run_mission(steps=4, options=FAST, record=True)
    fig = plot_mission(r)
    assert [ax.get_title().split("k = ")[1] for ax in fig.axes if ax.images][:3] == ["1", "2", "4"]


def test_fig8_returns_a_figure_and_its_legend_is_not_clipped(tmp_path):
    from uavsearch.experiments.fig8 import run_fig8
    from uavsearch.plots.maps import plot_fig8

    r = run_fig8()
    fig = plot_fig8(r, tmp_path / "fig8.png")
    assert isinstance(fig, Figure) and (tmp_path / "fig8.png").exists()
    assert _inside(fig, fig.legends[0])
    fig2 = Figure()
    axes = fig2.subplots(3, len(r.steps))
    assert plot_fig8(r, axes=axes) is fig2
