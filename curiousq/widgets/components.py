r"""Switch the agent's components on and off: overrides, labels, a training run, a panel.

The agent (:class:`curiousq.agents.Agent`) has one config field per
component, and the environment one reward field for the distance shaping.
A *variant* is a choice of six switches:

==============  ==============================  =====================================
switch          values                          what it sets
==============  ==============================  =====================================
``double``      True / False                    ``AgentConfig.double`` (eq. 3-4)
``dueling``     None / "max" / "mean"           ``AgentConfig.dueling`` (eq. 11)
``prioritized`` True / False                    ``AgentConfig.prioritized``
``icm``         True / False                    ``AgentConfig.icm`` (eq. 19-26)
``count_bonus`` None / "inverse" / "sqrt"       ``AgentConfig.count_bonus`` (eq. 18)
``shaping``     float >= 0 (0 = off)            ``Rewards.shaping`` of the environment
==============  ==============================  =====================================

Everything else comes from a base preset (default ``"improved"``). The
shaping is potential-based (Ng, Harada & Russell 1999): the environment adds
``shaping * (gamma * Phi(s') - Phi(s))`` with ``Phi(s)`` minus the number of
moves from ``s`` to the goal, and ``shaping_gamma`` is set to the agent's
discount so that the optimal policy does not change (the paper's pseudo-code
adds a "path reward" to R; this is the form of it that is safe).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

from curiousq.agents import TrainLog, get_preset, make_agent, make_env, train
from curiousq.envs import DEFAULT_REWARDS, GridMap
from curiousq.validate import finite_number

COMPONENTS: dict[str, str] = {
    "double": "Double DQN target (eq. 3-4)",
    "dueling": "dueling head (eq. 11): off, max or mean",
    "prioritized": "prioritized replay",
    "icm": "curiosity, ICM (eq. 19-26)",
    "count_bonus": "count bonus (eq. 18): off, 1/N or 1/sqrt N",
    "shaping": "potential-based distance shaping, weight (0 = off)",
}
"""The switches, in the order the panel shows them, with a one-line description."""

_CHOICES = {"dueling": (None, "max", "mean"), "count_bonus": (None, "inverse", "sqrt")}


def _check_switches(
    double: object,
    dueling: object,
    prioritized: object,
    icm: object,
    count_bonus: object,
    shaping: object,
) -> float:
    for name, value in (("double", double), ("prioritized", prioritized), ("icm", icm)):
        if not isinstance(value, bool):
            raise TypeError(f"{name} must be True or False, got {value!r}")
    for name, value in (("dueling", dueling), ("count_bonus", count_bonus)):
        if value not in _CHOICES[name]:
            raise ValueError(f"{name} must be one of {_CHOICES[name]}, got {value!r}")
    return finite_number(shaping, "shaping", low=0.0)


def component_overrides(
    *,
    double: bool = True,
    dueling: str | None = "max",
    prioritized: bool = True,
    icm: bool = True,
    count_bonus: str | None = None,
    shaping: float = 0.0,
    base: str = "improved",
) -> tuple[dict[str, Any], dict[str, Any]]:
    """The ``(agent overrides, env overrides)`` of a variant of the ``base`` preset.

    Parameters
    ----------
    double, dueling, prioritized, icm, count_bonus, shaping
        The switches (module docstring). The defaults are the paper's
        components: Double DQN, dueling (max), prioritized replay, ICM, no
        count bonus, no shaping.
    base : str, default "improved"
        Preset whose other settings (discount, rewards, starts, ...) are kept.

    Returns
    -------
    agent_overrides : dict
        Keyword arguments of :func:`curiousq.agents.make_agent`.
    env_overrides : dict
        Keyword arguments of :func:`curiousq.agents.make_env`: empty, or
        ``rewards`` with ``shaping`` and ``shaping_gamma`` set.

    Examples
    --------
    >>> agent_kw, env_kw = component_overrides(icm=False, shaping=0.01)
    >>> agent_kw["icm"], env_kw["rewards"].shaping, env_kw["rewards"].shaping_gamma
    (False, 0.01, 0.99)
    >>> component_overrides()[1]
    {}
    """
    weight = _check_switches(double, dueling, prioritized, icm, count_bonus, shaping)
    preset = get_preset(base)
    agent_kw: dict[str, Any] = {
        "double": double,
        "dueling": dueling,
        "prioritized": prioritized,
        "icm": icm,
        "count_bonus": count_bonus,
    }
    env_kw: dict[str, Any] = {}
    if weight > 0:
        rewards = preset.env.get("rewards", DEFAULT_REWARDS)
        gamma = preset.agent_config().gamma
        env_kw["rewards"] = dataclasses.replace(rewards, shaping=weight, shaping_gamma=gamma)
    return agent_kw, env_kw


def component_label(
    *,
    double: bool = True,
    dueling: str | None = "max",
    prioritized: bool = True,
    icm: bool = True,
    count_bonus: str | None = None,
    shaping: float = 0.0,
) -> str:
    """A short name of a variant, e.g. ``"Double DQN + dueling(max) + PER + ICM"``.

    Examples
    --------
    >>> component_label(double=False, dueling=None, prioritized=False, icm=False)
    'DQN'
    >>> component_label(icm=False, count_bonus="sqrt", shaping=0.01)
    'Double DQN + dueling(max) + PER + count(sqrt) + shaping 0.01'
    """
    weight = _check_switches(double, dueling, prioritized, icm, count_bonus, shaping)
    parts = ["Double DQN" if double else "DQN"]
    if dueling is not None:
        parts.append(f"dueling({dueling})")
    if prioritized:
        parts.append("PER")
    if icm:
        parts.append("ICM")
    if count_bonus is not None:
        parts.append(f"count({count_bonus})")
    if weight > 0:
        parts.append(f"shaping {weight:g}")
    return " + ".join(parts)


def train_variant(
    grid_map: GridMap | str,
    episodes: int,
    *,
    seed: int = 0,
    base: str = "improved",
    callbacks: Iterable[Callable[[TrainLog, Any], Any]] = (),
    eval_every: int | None = 50,
    progress: bool = True,
    agent_overrides: dict[str, Any] | None = None,
    env_overrides: dict[str, Any] | None = None,
    **switches: Any,
) -> tuple[Any, Any, TrainLog]:
    """Build the variant given by ``switches`` on ``grid_map`` and train it.

    Training runs with one BLAS thread (:func:`curiousq.agents.train`'s
    ``blas_threads=1``), as from the command line: on these small networks
    more threads only slow a click's retraining down.

    Parameters
    ----------
    grid_map : GridMap or str
        A map or the name of a shipped one.
    episodes : int
    seed : int
    base : str
        The preset the switches modify.
    callbacks, eval_every, progress
        Passed to :func:`curiousq.agents.train`.
    agent_overrides, env_overrides : dict, optional
        Further fields (e.g. ``{"lr": 1e-3}``), applied after the switches.
    **switches
        ``double``, ``dueling``, ``prioritized``, ``icm``, ``count_bonus``,
        ``shaping`` (:func:`component_overrides`).

    Returns
    -------
    (agent, env, log)

    Examples
    --------
    >>> from curiousq.envs import GridMap
    >>> agent, env, log = train_variant(GridMap.from_text("S.G\\n"), 2, icm=False,
    ...                                 progress=False)
    >>> len(log), agent.config.icm
    (2, False)
    """
    unknown = set(switches) - set(COMPONENTS)
    if unknown:
        raise TypeError(f"unknown switch(es) {sorted(unknown)}; switches: {', '.join(COMPONENTS)}")
    agent_kw, env_kw = component_overrides(base=base, **switches)
    env = make_env(base, grid_map, **{**env_kw, **(env_overrides or {})})
    agent = make_agent(
        base, env, seed=seed, **{**agent_kw, "episodes": episodes, **(agent_overrides or {})}
    )
    agent.name = component_label(**switches)
    log = train(agent, env, episodes, callbacks=callbacks, eval_every=eval_every, progress=progress)
    return agent, env, log


@dataclass
class ComponentPanel:
    """The widgets of :func:`component_panel`.

    Attributes
    ----------
    widget : ipywidgets.VBox
        What to display.
    controls : dict
        One control per switch of :data:`COMPONENTS`, by name.
    button : ipywidgets.Button
    output : ipywidgets.Output
        Where ``on_run``'s prints and figures go.
    """

    widget: Any
    controls: dict[str, Any] = field(default_factory=dict)
    button: Any = None
    output: Any = None

    def values(self) -> dict[str, Any]:
        """The switches as they are set now (keyword arguments of :func:`component_overrides`)."""
        return {name: control.value for name, control in self.controls.items()}


def component_panel(
    on_run: Callable[..., Any],
    *,
    defaults: dict[str, Any] | None = None,
    button_text: str = "train and compare",
) -> ComponentPanel:
    """ipywidgets for the six switches and a button that calls ``on_run(**switches)``.

    Parameters
    ----------
    on_run : callable
        A plain function of the switches (the keyword arguments of
        :func:`component_overrides`), e.g. one that calls
        :func:`train_variant` and redraws a comparison; called inside the
        panel's output area when the button is clicked.
    defaults : dict, optional
        Initial switch values (default: the paper's components).
    button_text : str

    Returns
    -------
    ComponentPanel
        ``display(panel.widget)`` shows it; ``panel.button.click()`` runs
        ``on_run`` as a click would.
    """
    import ipywidgets as widgets

    if not callable(on_run):
        raise TypeError(f"on_run must be callable, got {on_run!r}")
    values = {
        "double": True,
        "dueling": "max",
        "prioritized": True,
        "icm": True,
        "count_bonus": None,
        "shaping": 0.0,
        **(defaults or {}),
    }
    _check_switches(**values)
    style = {"description_width": "initial"}
    controls: dict[str, Any] = {}
    for name in ("double", "prioritized", "icm"):
        controls[name] = widgets.Checkbox(value=values[name], description=COMPONENTS[name])
    controls["dueling"] = widgets.Dropdown(
        options=[("off", None), ("max (paper)", "max"), ("mean", "mean")],
        value=values["dueling"],
        description="dueling head",
        style=style,
    )
    controls["count_bonus"] = widgets.Dropdown(
        options=[("off", None), ("1/N (eq. 18)", "inverse"), ("1/sqrt N", "sqrt")],
        value=values["count_bonus"],
        description="count bonus",
        style=style,
    )
    controls["shaping"] = widgets.BoundedFloatText(
        value=values["shaping"],
        min=0.0,
        max=1.0,
        step=0.005,
        description="shaping weight",
        style=style,
    )
    controls = {name: controls[name] for name in COMPONENTS}  # the documented order
    button = widgets.Button(description=button_text, button_style="primary")
    output = widgets.Output()
    panel = ComponentPanel(
        widgets.VBox([*controls.values(), button, output]), controls, button, output
    )

    def clicked(_: Any) -> None:
        with output:
            on_run(**panel.values())

    button.on_click(clicked)
    return panel
