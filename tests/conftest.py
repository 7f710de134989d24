import os
from pathlib import Path

_BUILD = Path(__file__).resolve().parents[1] / "build"
os.environ.setdefault("MPLCONFIGDIR", str(_BUILD / "mpl"))
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("RAY_AUTH_MODE", "disabled")

from hypothesis import settings  # noqa: E402

settings.register_profile("ci", max_examples=60, deadline=None)
settings.load_profile("ci")


def pytest_collection_modifyitems(config, items):
    """The tests marked `slow` start first (the order is otherwise kept), so that under
    pytest-xdist (`make test`: -n auto --dist loadgroup) no long test starts last on one
    worker while the others are idle."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)
