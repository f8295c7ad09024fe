"""Learning curves of training logs, and a ``train`` callback that redraws them live.

:func:`draw_curves` draws one or more :class:`~curiousq.agents.TrainLog`
objects side by side: the success rate of the training episodes (a moving
average) and the greedy path of each periodic evaluation, as its length
divided by the shortest possible length (1 = optimal; a cross at the top
where the greedy path did not reach the goal). :class:`LivePlot` calls it
every few episodes from inside :func:`curiousq.agents.train` and replaces
the picture in the notebook's output.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from curiousq.agents import TrainLog
from curiousq.validate import positive_int

X_AXES = ("episode", "env_steps")
FAILED = 2.6  # where a greedy path that missed the goal is drawn, in units of the optimum


def moving_average(values: Any, window: int) -> np.ndarray:
    """Mean of the last ``window`` values at each position (fewer at the start).

    Examples
    --------
    >>> moving_average([1.0, 0.0, 1.0, 1.0], 2).tolist()
    [1.0, 0.5, 0.5, 1.0]
    """
    positive_int(window, "window")
    x = np.asarray(values, dtype=np.float64)
    if x.ndim != 1:
        raise ValueError(f"values must be one-dimensional, got shape {x.shape}")
    csum = np.concatenate([[0.0], np.cumsum(x)])
    hi = np.arange(1, x.size + 1)
    lo = np.maximum(hi - window, 0)
    return (csum[hi] - csum[lo]) / (hi - lo)


def _check_logs(logs: TrainLog | Mapping[str, TrainLog]) -> dict[str, TrainLog]:
    if isinstance(logs, TrainLog):
        return {"run": logs}
    if not isinstance(logs, Mapping) or not logs:
        raise TypeError("logs must be a TrainLog or a non-empty dict label -> TrainLog")
    for label, log in logs.items():
        if not isinstance(log, TrainLog):
            raise TypeError(f"logs[{label!r}] must be a TrainLog, got {type(log).__name__}")
    return dict(logs)


def draw_curves(
    logs: TrainLog | Mapping[str, TrainLog],
    *,
    window: int = 50,
    x: str = "episode",
    fig: Any = None,
    title: str | None = None,
) -> Any:
    """Draw the success rate and the greedy path quality of one or more training runs.

    Parameters
    ----------
    logs : TrainLog or dict label -> TrainLog
    window : int, default 50
        Episodes in the moving average of the success rate.
    x : {"episode", "env_steps"}
        Horizontal axis: episodes, or environment steps (the cost of training).
    fig : matplotlib Figure, optional
        Drawn into (cleared first); default a new ``matplotlib.figure.Figure``,
        which pyplot does not manage, so a notebook shows it only when told to.
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
        With two axes: success rate, and greedy length / optimal length.

    Examples
    --------
    >>> from curiousq.agents import TrainLog
    >>> fig = draw_curves({"empty": TrainLog()})
    >>> [ax.get_title() for ax in fig.axes]
    ['success rate of the training episodes', 'greedy path at each evaluation']
    """
    from matplotlib.figure import Figure

    logs = _check_logs(logs)
    if x not in X_AXES:
        raise ValueError(f"x must be one of {X_AXES}, got {x!r}")
    if fig is None:
        fig = Figure(figsize=(11, 3.8), layout="constrained")
    fig.clear()
    ax_success, ax_path = fig.subplots(1, 2)
    for i, (label, log) in enumerate(logs.items()):
        color = f"C{i % 10}"
        if len(log):
            xs = log["episode"] + 1 if x == "episode" else log["env_steps"]
            ax_success.plot(xs, moving_average(log["success"], window), color=color, label=label)
        if log.n_evals:
            at = log.eval("episode")
            if x == "env_steps":  # the steps done when each evaluation ran
                steps = log["env_steps"]
                at = steps[np.clip(at.astype(int) - 1, 0, len(steps) - 1)] if len(steps) else at
            reached = log.eval("reached").astype(bool)
            ratio = log.eval("length") / log.eval("optimal_length")
            ax_path.plot(at[reached], ratio[reached], "o-", ms=3, color=color, label=label)
            ax_path.plot(at[~reached], np.full((~reached).sum(), FAILED), "x", color=color)
    xlabel = "episode" if x == "episode" else "environment steps"
    ax_success.set(
        title="success rate of the training episodes",
        xlabel=xlabel,
        ylabel=f"reached the goal (mean of {window})",
        ylim=(-0.03, 1.03),
    )
    ax_path.axhline(1.0, color="k", lw=0.8, ls="--")
    ax_path.set(
        title="greedy path at each evaluation",
        xlabel=xlabel,
        ylabel="length / shortest length",
        ylim=(0.9, FAILED + 0.2),
    )
    ax_path.set_yticks([1.0, 1.5, 2.0, FAILED], ["1", "1.5", "2", "missed\nthe goal"])
    if any(len(log) for log in logs.values()):
        ax_success.legend(fontsize=8, loc="upper left")
    if title:
        fig.suptitle(title)
    return fig


class LivePlot:
    """A :func:`curiousq.agents.train` callback that redraws :func:`draw_curves` as it trains.

    Parameters
    ----------
    every : int, default 25
        Redraw after every ``every`` episodes (and whenever called with
        ``force``).
    label : str, default "training"
        Label of the run being trained.
    reference : dict label -> TrainLog, optional
        Finished runs drawn next to it, for comparison.
    window, x, title
        As for :func:`draw_curves`.
    display : bool, default True
        Show the figure in the notebook (IPython's ``display`` with a
        display id, updated in place). False only draws (tests, scripts).

    Attributes
    ----------
    figure : matplotlib Figure
    draws : int
        How many times the figure has been drawn.

    Examples
    --------
    >>> from curiousq.agents import make_agent, make_env, train
    >>> from curiousq.envs import GridMap
    >>> env = make_env("improved", GridMap.from_text("S.G\\n"))
    >>> live = LivePlot(every=2, display=False)
    >>> log = train(make_agent("improved", env), env, 4, callbacks=[live], progress=False)
    >>> live.draws
    2
    """

    def __init__(
        self,
        every: int = 25,
        *,
        label: str = "training",
        reference: Mapping[str, TrainLog] | None = None,
        window: int = 50,
        x: str = "episode",
        title: str | None = None,
        display: bool = True,
    ) -> None:
        from matplotlib.figure import Figure

        positive_int(every, "every")
        self.every, self.label, self.window, self.x, self.title = (
            int(every),
            label,
            window,
            x,
            title,
        )
        self.reference = _check_logs(reference) if reference else {}
        if label in self.reference:
            raise ValueError(f"label {label!r} is already a reference run")
        self.show = bool(display)
        self.figure = Figure(figsize=(11, 3.8), layout="constrained")
        self.draws = 0
        self._handle: Any = None

    def draw(self, log: TrainLog) -> Any:
        """Draw ``log`` (and the references) into :attr:`figure`; show it if displaying."""
        draw_curves(
            {**self.reference, self.label: log},
            window=self.window,
            x=self.x,
            fig=self.figure,
            title=self.title,
        )
        self.draws += 1
        if self.show:
            from IPython.display import display

            if self._handle is None:
                self._handle = display(self.figure, display_id=True)
            else:
                self._handle.update(self.figure)
        return self.figure

    def __call__(self, log: TrainLog, agent: Any = None, force: bool = False) -> None:
        """The callback: redraw every ``every`` episodes. Returns None (never stops training)."""
        if force or len(log) % self.every == 0:
            self.draw(log)
