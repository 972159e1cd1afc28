"""Rendering of the live traces a person wants to see (tie power or bus-15 power, the farm voltage, and the
agent's actions): ``render_mode="rgb_array"`` draws them off-screen into an RGB array (matplotlib's Agg canvas,
without touching pyplot's backend), ``render_mode="human"`` into a live matplotlib window (:class:`TraceWindow`).
"""

from __future__ import annotations

import numpy as np


def _draw(fig, trace: list[tuple], task, title: str) -> list:
    """The three panels of ``trace`` rows (t, P, V, then every element of the applied action) into the empty
    figure ``fig``, each action element labelled with its name (``task.action_names``); returns the lines (P, V,
    then one per action element)."""
    arr = np.array(trace, dtype=float)
    axes = fig.subplots(3, 1, sharex=True)
    t = arr[:, 0]
    lines = [axes[0].plot(t, arr[:, 1], color="tab:blue")[0], axes[1].plot(t, arr[:, 2], color="tab:green")[0]]
    axes[0].set_ylabel(task.trace_labels[0])
    axes[1].set_ylabel(task.trace_labels[1])
    for i in range(arr.shape[1] - 3):
        lines.append(axes[2].plot(t, arr[:, 3 + i], label=task.action_names[i])[0])
    axes[2].set_ylim(-1.05, 1.05)
    axes[2].set_ylabel("action")
    axes[2].set_xlabel("time (s)")
    axes[2].legend(loc="upper right", fontsize=7)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=8)
    fig.tight_layout()
    return lines


def render_traces(trace: list[tuple], task, title: str) -> np.ndarray:
    """An RGB frame (uint8, 384 x 512 x 3) of the traces."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.8), dpi=80)
    canvas = FigureCanvasAgg(fig)
    _draw(fig, trace, task, title)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[:, :, :3].copy()


class TraceWindow:
    """A matplotlib window (pyplot's interactive backend) showing the traces, redrawn by :meth:`update`."""

    def __init__(self, task):
        import matplotlib.pyplot as plt

        self._plt = plt
        self.task = task
        self.fig = plt.figure("wind_grid_envs", figsize=(6.4, 4.8), dpi=80)
        self.lines: list = []
        self.title = None
        plt.ion()
        plt.show(block=False)

    def update(self, trace: list[tuple], title: str, pause_s: float) -> None:
        """Show ``trace`` and let the window's event loop run for ``pause_s`` seconds."""
        if title != self.title or not self.lines:  # a new episode: lay the panels out again
            self.fig.clear()
            self.lines = _draw(self.fig, trace, self.task, title)
            self.title = title
        else:
            arr = np.array(trace, dtype=float)
            for k, line in enumerate(self.lines):
                line.set_data(arr[:, 0], arr[:, k + 1])
            for ax in self.fig.axes[:2]:
                ax.relim()
                ax.autoscale_view()
            self.fig.axes[2].set_xlim(arr[0, 0], max(arr[-1, 0], arr[0, 0] + 1e-3))
        self.fig.canvas.draw_idle()
        self._plt.pause(pause_s)

    def close(self) -> None:
        self._plt.close(self.fig)
