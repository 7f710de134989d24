"""Plots of maps, missions and experiment results (matplotlib, Agg backend)."""

from __future__ import annotations

import functools


def literal_text(draw):
    """Draw with every text taken literally: a ``$`` in a scenario, method or
    planner name is a dollar sign, never matplotlib's mathtext (which could
    fail on it after the work is done). Our own labels use no mathtext."""
    @functools.wraps(draw)
    def drawn(*args, **kwargs):
        import matplotlib

        with matplotlib.rc_context({"text.parse_math": False}):
            return draw(*args, **kwargs)

    return drawn


def png_bytes(fig, dpi: int = 110) -> bytes:
    """The figure as PNG bytes, made in memory (so that every output of a
    command can be made before any is written), and the figure closed."""
    import io

    import matplotlib.pyplot as plt

    try:
        png = io.BytesIO()
        fig.savefig(png, format="png", dpi=dpi)
        return png.getvalue()
    finally:
        plt.close(fig)
