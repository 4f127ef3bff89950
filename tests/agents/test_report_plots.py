"""agents.report's plots stay readable with a full leaderboard: a colour per agent, and the
legend beside the axes rather than over the lines."""

from __future__ import annotations

import matplotlib.pyplot as plt
from matplotlib.colors import to_hex

from agents.report import _COLOURS, _colour, _legend_outside


def test_every_agent_gets_its_own_colour() -> None:
    for n in (3, len(_COLOURS), 11, 20):  # the v1 leaderboards rank 9-11 agents
        colours = {to_hex(_colour(k, n)) for k in range(n)}
        assert len(colours) == n
    assert _colour(0, 3) == _COLOURS[0]  # the default cycle while it suffices


def test_legend_sits_right_of_the_axes() -> None:
    fig, ax = plt.subplots()
    for k in range(11):
        ax.plot([0, 1], [k, k], label=f"agent {k}")
    _legend_outside(ax)
    fig.canvas.draw()
    legend_box = ax.get_legend().get_window_extent()
    axes_box = ax.get_window_extent()
    assert legend_box.x0 >= axes_box.x1  # nothing of the legend over the plot
    plt.close(fig)
