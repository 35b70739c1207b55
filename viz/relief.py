"""The ground under a plan's overview picture: the elevation model as light filled height bands with labelled
contour lines, m AMSL, and a colour bar (matplotlib; the recording's mesh is :mod:`viz.terrain`)."""

from __future__ import annotations

import numpy as np
from matplotlib.ticker import MaxNLocator

from viz.terrain import sample_ground

#: the overview's ground is sampled on at most this many points (a picture needs far fewer than the mesh)
MAX_SAMPLES = 40_000
#: about this many contour intervals, at round heights
LEVELS = 10
#: how strongly the height bands show under the fields (0: not at all, 1: opaque)
BAND_ALPHA = 0.25
CONTOUR_COLOR = "#6D5B4B"
COLORMAP = "terrain"


def draw_relief(ax, terrain, bounds: tuple[float, float, float, float]):
    """Draw the ground over ``bounds`` (local ``x0, y0, x1, y1`` m) on ``ax``, under everything else: filled
    height bands (light) and thin contour lines labelled in m AMSL; gaps where the model has no height.

    Returns the filled :class:`~matplotlib.contour.QuadContourSet` (for a colour bar), or None when the model
    has no height over ``bounds``.
    """
    ground = sample_ground(terrain, bounds, max_vertices=MAX_SAMPLES)
    height = np.ma.masked_invalid(ground.height)
    if height.count() < 4 or float(height.max()) == float(height.min()):
        return None
    levels = MaxNLocator(nbins=LEVELS, steps=[1, 2, 2.5, 5, 10]).tick_values(float(height.min()),
                                                                            float(height.max()))
    bands = ax.contourf(ground.x, ground.y, height, levels=levels, cmap=COLORMAP, alpha=BAND_ALPHA, zorder=0,
                        antialiased=True)
    lines = ax.contour(ground.x, ground.y, height, levels=levels, colors=CONTOUR_COLOR, linewidths=0.5,
                       alpha=0.7, zorder=0.5)
    ax.clabel(lines, lines.levels[::2], fmt="%g m", fontsize=6, colors=CONTOUR_COLOR, inline=True)
    return bands


def relief_colorbar(fig, ax, bands) -> None:
    """A slim colour bar of the height bands beside ``ax``, labelled in m AMSL."""
    bar = fig.colorbar(bands, ax=ax, shrink=0.6, pad=0.01, aspect=30)
    bar.set_label("ground (m AMSL)")
