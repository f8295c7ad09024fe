import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

from curiousq.agents import TrainLog, make_agent, make_env, train
from curiousq.envs import GridMap
from curiousq.widgets import LivePlot, draw_curves, moving_average

TINY = GridMap.from_text("S..\n.#.\n..G\n")


def _log(episodes=6, eval_every=2):
    env = make_env("improved", TINY)
    agent = make_agent("improved", env, seed=0, lr=1e-3)
    return train(agent, env, episodes, eval_every=eval_every, progress=False)


def test_moving_average_by_hand():
    x = np.array([1.0, 0.0, 0.0, 1.0, 1.0])
    expected = [1.0, 0.5, 1 / 3, 1 / 3, 2 / 3]
    assert np.allclose(moving_average(x, 3), expected)
    assert np.allclose(moving_average(x, 1), x)
    assert np.allclose(moving_average(x, 100), np.cumsum(x) / np.arange(1, 6))
    assert moving_average([], 5).shape == (0,)


@pytest.mark.parametrize(
    ("window", "error"), [(0, ValueError), (1.5, TypeError), (True, TypeError)]
)
def test_moving_average_refuses_bad_windows(window, error):
    with pytest.raises(error, match="window"):
        moving_average([1.0], window)


def test_draw_curves_draws_every_run_and_its_evaluations():
    log = _log()
    fig = draw_curves({"a": log, "b": log}, window=2)
    ax_success, ax_path = fig.axes
    lines = ax_success.get_lines()
    assert len(lines) == 2
    assert np.allclose(lines[0].get_ydata(), moving_average(log["success"], 2))
    assert np.array_equal(lines[0].get_xdata(), np.arange(1, 7))
    # per run: reached evaluations as a line, missed ones as crosses (plus the y = 1 guide)
    reached = log.eval("reached").astype(bool)
    drawn = ax_path.get_lines()[0]
    assert np.array_equal(drawn.get_xdata(), log.eval("episode")[reached])
    ratio = log.eval("length") / log.eval("optimal_length")
    assert np.allclose(drawn.get_ydata(), ratio[reached])


def test_draw_curves_in_environment_steps():
    log = _log()
    fig = draw_curves(log, x="env_steps")
    assert np.array_equal(fig.axes[0].get_lines()[0].get_xdata(), log["env_steps"])
    assert fig.axes[0].get_xlabel() == "environment steps"


def test_draw_curves_refuses_bad_input():
    with pytest.raises(TypeError, match="TrainLog"):
        draw_curves({"a": [1, 2]})
    with pytest.raises(TypeError, match="TrainLog"):
        draw_curves({})
    with pytest.raises(ValueError, match="x must be"):
        draw_curves(TrainLog(), x="time")


def test_live_plot_redraws_every_n_episodes_and_never_stops_training():
    live = LivePlot(every=2, display=False, reference={"before": _log(2, 2)})
    env = make_env("improved", TINY)
    agent = make_agent("improved", env, seed=0)
    log = train(agent, env, 5, callbacks=[live], progress=False)
    assert len(log) == 5  # the callback returned None each time: training went on
    assert live.draws == 2  # after episodes 2 and 4
    live(log, agent, force=True)
    assert live.draws == 3
    labels = [t.get_text() for t in live.figure.axes[0].get_legend().get_texts()]
    assert labels == ["before", "training"]


def test_live_plot_refuses_bad_input():
    with pytest.raises(ValueError, match="every"):
        LivePlot(every=0)
    with pytest.raises(ValueError, match="reference"):
        LivePlot(label="a", reference={"a": TrainLog()})


def test_live_plot_displays_once_then_updates_in_place(monkeypatch):
    ipython_display = pytest.importorskip("IPython.display")
    shown, updated = [], []

    class Handle:
        def update(self, obj):
            updated.append(obj)

    def fake_display(obj, display_id=False):
        shown.append((obj, display_id))
        return Handle()

    monkeypatch.setattr(ipython_display, "display", fake_display)
    live = LivePlot(every=1)
    log = _log(2, 2)
    live(log)
    live(log)
    live(log)
    assert shown == [(live.figure, True)]  # displayed once, with a display id
    assert updated == [live.figure, live.figure]  # then updated in place
