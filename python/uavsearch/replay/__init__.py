"""Replays of missions: record files with their metadata, GIF and MP4
animations, and a self-contained interactive HTML viewer (one record, or two
side by side in step).

```python
import uavsearch as us
from uavsearch.replay import Record, write_gif, write_html

us.run_mission(us.Scenario.paper(), "csmtpe", seed=0, record_to="csmtpe.npz")   # streamed to disk
us.run_mission(us.Scenario.paper(), "greedy", seed=0, record_to="greedy.npz")
write_html(["csmtpe.npz", "greedy.npz"], "compare.html")   # side by side, in step
write_gif(Record.load("csmtpe.npz"), "csmtpe.gif")
```
"""

from .animate import ReplayError, ffmpeg_path, write_gif, write_mp4
from .html import render_html, write_html
from .record import FORMAT_VERSION, Record, RecordError, RecordWriter, as_record

__all__ = ["FORMAT_VERSION", "Record", "RecordError", "RecordWriter", "ReplayError", "as_record", "ffmpeg_path",
           "render_html", "write_gif", "write_html", "write_mp4"]
