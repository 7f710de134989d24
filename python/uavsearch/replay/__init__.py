"""Replays of missions: record files with their metadata, GIF and MP4
animations, PNG frames, GeoJSON, and a self-contained interactive HTML viewer
(1 to 6 records side by side, in step).

```python
import uavsearch as us
from uavsearch.replay import Record, write_gif, write_html

us.run_mission(us.Scenario.paper(), "csmtpe", seed=0, record_to="csmtpe.npz")   # streamed to disk
us.run_mission(us.Scenario.paper(), "greedy", seed=0, record_to="greedy.npz")
write_html(["csmtpe.npz", "greedy.npz"], "compare.html")   # side by side, in step (up to 6)
write_gif(Record.load("csmtpe.npz"), "csmtpe.gif")
```
"""

from .record import FORMAT_VERSION, Record, RecordError, RecordWriter, as_record

# The writers need matplotlib; they are imported when first used, so that
# recording a mission (run_mission(record_to=...)) does not import it.
_LAZY = {"ReplayError": "animate", "frame_figure": "animate", "ffmpeg_path": "animate", "write_gif": "animate", "write_mp4": "animate",
         "render_html": "html", "write_html": "html"}


def __getattr__(name):
    if name in _LAZY:
        from importlib import import_module

        return getattr(import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

__all__ = ["FORMAT_VERSION", "frame_figure", "Record", "RecordError", "RecordWriter", "ReplayError", "as_record", "ffmpeg_path",
           "render_html", "write_gif", "write_html", "write_mp4"]
