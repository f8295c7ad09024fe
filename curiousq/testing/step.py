r"""The whole-step check: one improved learning step, several times, across a target copy.

curiousq's reference is :func:`curiousq.agents.reference.update`, the
improved agent's update in one file (bit for bit the library's
:meth:`~curiousq.agents.Agent.update`). The check builds a small improved
agent (its replay filled by random play on the 20 x 20 map), gives your
implementation its initial weights, then for each update draws the batch on
curiousq's side (prioritized replay, importance weights) and hands the *same*
batch to your step, and compares the TD errors and all weights afterwards.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from curiousq.exercises.engine import same
from curiousq.testing.functions import register_check
from curiousq.testing.report import DTYPES, Report, SubCheck, bad_input, tolerance
from curiousq.testing.runner import AnswerRaised, guarded, raised_message, to_numpy

NETWORKS = ("online", "target", "icm")
"""The keys of the weights dict: the Q network, its target copy, the ICM (forward, then inverse)."""

SUBCHECKS = (
    "weights copied in and out",
    "TD errors of every update",
    "online network after every update",
    "target network across the target copies",
    "ICM after every update",
)


class _Recorder:
    """curiousq's replay, recording each batch it gives and each TD error it gets."""

    def __init__(self, replay: Any) -> None:
        self.replay, self.batches, self.td = replay, [], []

    def sample(self, batch_size: int):
        out = self.replay.sample(batch_size)
        self.batches.append(out)
        return out

    def update_priorities(self, indices, td_errors):
        self.td.append(np.array(td_errors))
        self.replay.update_priorities(indices, td_errors)


class _Replayer:
    """The recorded batches again (changed by ``transform``), for a variant of the update."""

    def __init__(self, batches: list, transform: Callable[[Any, Any], tuple]) -> None:
        self.batches, self.transform, self.td = list(batches), transform, []

    def sample(self, batch_size: int):
        batch, idx, w = self.batches[len(self.td)]
        batch, w = self.transform(batch, w)
        return batch, idx, w

    def update_priorities(self, indices, td_errors):
        self.td.append(np.array(td_errors))


def _same_batch(batch, w):
    return batch, w


def _live(batch, w):
    live = np.zeros_like(batch.terminated)
    return type(batch)(batch.obs, batch.action, batch.reward, batch.next_obs, live), w


def _unweighted(batch, w):
    return batch, np.ones_like(w)


VARIANTS: dict[str, tuple[dict, Callable]] = {
    "no terminal mask (terminated transitions bootstrapped)": ({}, _live),
    "the importance weights left out of the TD loss": ({}, _unweighted),
    "the curiosity reward left out of the total reward (eq. 20)": ({"i_scale": 0.0}, _same_batch),
    "the target network never copied": ({"target_replace_iter": 10**9}, _same_batch),
    "the target network copied after every update": ({"target_replace_iter": 1}, _same_batch),
    "no discount (gamma = 1)": ({"gamma": 1.0}, _same_batch),
}
"""Named wrong updates: ``(config changes, batch transform)`` applied to the reference update."""


def _split(flat: np.ndarray, template: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """A flat weight vector as the named arrays of ``template`` (same order and shapes)."""
    out, i = {}, 0
    for name, like in template.items():
        out[name] = flat[i : i + like.size].reshape(like.shape).copy()
        i += like.size
    return out


def filled_agent(
    seed: int = 0,
    dtype: str = "float64",
    memory: int = 300,
    batch_size: int = 32,
    target_replace_iter: int = 2,
):
    """An improved agent on the 20 x 20 map, its replay filled by ``memory`` random steps.

    Every fifth stored transition is marked terminal (random play seldom ends
    an episode), so that every batch tests the terminal mask.
    """
    from curiousq.agents import make_agent, make_env

    env = make_env("improved", "20x20-1")
    agent = make_agent(
        "improved",
        env,
        seed=seed,
        memory=memory,
        batch_size=batch_size,
        target_replace_iter=target_replace_iter,
        dtype=dtype,
    )
    play = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    while len(agent.replay) < memory:
        action = int(play.integers(4))
        obs2, r_e, term, trunc, _ = env.step(action)
        # random play seldom ends an episode: every 5th transition is stored as terminal,
        # so that each batch has terminal ones (the update's arithmetic does not mind)
        agent.replay.add(obs, action, r_e, obs2, term or len(agent.replay) % 5 == 0)
        obs = env.reset()[0] if term or trunc else obs2
    return agent


def _templates(agent) -> dict[str, dict[str, np.ndarray]]:
    online = agent.online.parameters()
    return {"online": online, "target": online, "icm": agent.icm.networks.parameters()}


def _snapshot(state, templates) -> dict[str, dict[str, np.ndarray]]:
    flats = {"online": state.q, "target": state.q_target, "icm": state.icm}
    return {k: _split(flats[k], templates[k]) for k in NETWORKS}


def _reference_run(agent, n_updates: int, replay: Any, changes: Mapping[str, Any]):
    """Snapshots after each update of the reference update on ``replay``; and the TD errors."""
    from curiousq.agents.reference import ReferenceState, update

    state = ReferenceState.from_agent(agent)
    if changes:
        state.config = dataclasses.replace(state.config, **changes)
    if replay is None:
        replay = _Recorder(state.replay)
    state.replay = replay
    templates = _templates(agent)
    first = _snapshot(state, templates)
    snaps = []
    for _ in range(n_updates):
        update(state)
        snaps.append(_snapshot(state, templates))
    return first, snaps, replay


def _as_arrays(weights: Any, templates: Mapping[str, Mapping[str, np.ndarray]], key: str):
    """The user's weights of network ``key`` as a tuple in curiousq's order, or a problem."""
    if not isinstance(weights, Mapping) or key not in weights:
        return None, f"copy_out() must return a dict with the keys {NETWORKS}"
    mine = weights[key]
    names = list(templates[key])
    if not isinstance(mine, Mapping) or set(names) - set(mine):
        missing = sorted(set(names) - set(mine)) if isinstance(mine, Mapping) else names
        return None, f"copy_out()[{key!r}] lacks {missing} (curiousq's names: {names})"
    return tuple(np.asarray(to_numpy(mine[n]), dtype=float) for n in names), ""


@register_check("improved_step", SUBCHECKS)
def check_improved_step(
    step: Any,
    *,
    copy_in: Any,
    copy_out: Any,
    n_updates: int = 4,
    dtype: str = "float64",
    seed: int = 0,
    memory: int = 300,
    batch_size: int = 32,
    target_replace_iter: int = 2,
) -> Report:
    r"""One whole improved learning step (PER batch, ICM, eq. 20, Double DQN, dueling, Adam).

    Your side is three functions:

    ``copy_in(weights, config)``
        Set up your learner: ``weights`` is
        ``{"online": ..., "target": ..., "icm": ...}``, each a dict name ->
        array in curiousq's layout (the Q network's
        :meth:`~curiousq.nn.DuelingNetwork.parameters`: ``trunk.0.W`` of shape
        ``(n_in, n_out)`` (``torch.nn.Linear.weight`` is its transpose), the
        head ``head.streams`` with column 0 the value, columns 1.. the
        advantages; the ICM's ``forward.0.W`` ... ``inverse.2.b``).
        ``config`` is the :class:`~curiousq.agents.AgentConfig` (``gamma``,
        ``lr``, ``icm_lr`` (``None``: ``lr``), ``eta``, ``beta`` (the forward
        share), ``e_scale``, ``i_scale``, ``target_replace_iter``); Adam with
        betas (0.9, 0.999) and eps 1e-8, fresh moments.
    ``step(batch) -> td_errors``
        One update from ``batch``, a dict of ``obs`` (B, d), ``action`` (B,)
        int, ``reward`` (B,) (extrinsic), ``next_obs`` (B, d), ``terminated``
        (B,) bool and ``weights`` (B,) (importance weights): the ICM's losses,
        its reward ``eta L_F`` per transition and its Adam step; the total
        reward (eq. 20); the Double DQN target; the weighted TD loss (eq. 24);
        Adam; the target copy every ``target_replace_iter`` of your updates.
        Returns the TD errors ``Q(s, a) - y`` (B,) (curiousq's replay uses its
        own for the priorities, so the batches stay the same).
    ``copy_out() -> weights``
        Your current weights, in the layout of ``copy_in``'s.

    Sub-checks: *weights copied in and out* (before any update), *TD errors
    of every update*, *online network after every update*, *target network
    across the target copies* (with ``target_replace_iter=2`` and 4 updates:
    copied after updates 2 and 4), *ICM after every update*. Tolerance:
    training (``atol=1e-10`` float64, ``1e-4`` float32). Named mistakes: no
    terminal mask, the importance weights left out, the curiosity reward left
    out, the target never copied or copied every update, no discount.
    """
    name = "improved_step"
    if dtype not in DTYPES:
        return bad_input(name, f"dtype must be one of {DTYPES}, got {dtype!r}")
    for label, fn in (("step", step), ("copy_in", copy_in), ("copy_out", copy_out)):
        if not callable(fn):
            return bad_input(name, f"{label} must be a function, got {type(fn).__name__}", dtype)
    if not (isinstance(n_updates, int) and n_updates >= 1):
        return bad_input(name, f"n_updates must be an int >= 1, got {n_updates!r}", dtype)
    rtol, atol = tolerance("training", dtype)
    agent = filled_agent(seed, dtype, memory, batch_size, target_replace_iter)
    templates = _templates(agent)
    first, snaps, recorder = _reference_run(agent, n_updates, None, {})
    results: dict[str, SubCheck] = {}
    variants: dict[str, Any] = {}

    def diagnose(key: str, k: int, got: Any) -> str:
        for label, (changes, transform) in VARIANTS.items():
            if label not in variants:
                replayer = _Replayer(recorder.batches, transform)
                variants[label] = _reference_run(agent, n_updates, replayer, changes)
            _, v_snaps, v_replay = variants[label]
            wrong = v_replay.td[k] if key == "td" else _tuple(v_snaps[k][key])
            right = recorder.td[k] if key == "td" else _tuple(snaps[k][key])
            if not same(right, wrong, rtol, atol) and same(wrong, got, rtol, atol):
                return f"likely mistake: {label}"
        return ""

    user_copy_in, user_step, user_copy_out = guarded(copy_in), guarded(step), guarded(copy_out)
    try:
        user_copy_in(
            {k: {n: a.copy() for n, a in first[k].items()} for k in NETWORKS}, agent.config
        )
        got0 = user_copy_out()
    except AnswerRaised as err:
        return _failed_all(name, raised_message(err, "setup (copy_in, copy_out)", None), dtype)
    problem = ""
    for key in NETWORKS:
        arrays, problem = _as_arrays(got0, templates, key)
        if problem:
            break
        if not same(_tuple(first[key]), arrays, rtol, atol):
            results["weights copied in and out"] = SubCheck(
                "weights copied in and out",
                False,
                f"copy_out() right after copy_in() differs in {key!r}: the layouts do not "
                "match (W of shape (n_in, n_out): torch's weight is W.T; column 0 of "
                "head.streams is V)",
                {"network": key, "names": list(templates[key])},
                _tuple(first[key]),
                arrays,
            )
            break
    if problem:
        return _failed_all(name, problem, dtype)
    results.setdefault(
        "weights copied in and out",
        SubCheck("weights copied in and out", True, "copy_out() returns what copy_in() got"),
    )
    pending = {
        "td": SUBCHECKS[1],
        "online": SUBCHECKS[2],
        "target": SUBCHECKS[3],
        "icm": SUBCHECKS[4],
    }
    for k in range(n_updates):
        batch, _, w = recorder.batches[k]
        given = {
            "obs": batch.obs.copy(),
            "action": batch.action.copy(),
            "reward": batch.reward.copy(),
            "next_obs": batch.next_obs.copy(),
            "terminated": batch.terminated.copy(),
            "weights": w.copy(),
        }
        try:
            td = np.asarray(to_numpy(user_step(given)), dtype=float)
            got = user_copy_out()
        except AnswerRaised as err:
            message = raised_message(err, f"update {k + 1}", None)
            for sub in pending.values():
                results.setdefault(sub, SubCheck(sub, False, message))
            break
        checks = {"td": (recorder.td[k], td)}
        for key in NETWORKS:
            arrays, problem = _as_arrays(got, templates, key)
            checks[key] = (_tuple(snaps[k][key]), arrays if not problem else None)
        for key, (expected, mine) in checks.items():
            sub = pending[key]
            if sub in results:
                continue
            if mine is None:
                results[sub] = SubCheck(sub, False, problem)
            elif not same(expected, mine, rtol, atol):
                copied = (k + 1) % target_replace_iter == 0
                note = " (a target copy was due)" if key == "target" and copied else ""
                why = diagnose(key, k, mine)
                if key != "td":  # shown by parameter name
                    expected = dict(zip(templates[key], expected, strict=True))
                    mine = dict(zip(templates[key], mine, strict=True))
                results[sub] = SubCheck(
                    sub,
                    False,
                    f"differs from curiousq after update {k + 1} of {n_updates}{note}",
                    {"update": k + 1, "batch": given},
                    expected,
                    mine,
                    why,
                )
    for sub in pending.values():
        results.setdefault(
            sub, SubCheck(sub, True, f"agrees with curiousq after each of {n_updates} updates")
        )
    return Report(name, tuple(results[s] for s in SUBCHECKS), dtype, (rtol, atol))


def _tuple(named: Mapping[str, np.ndarray]) -> tuple[np.ndarray, ...]:
    return tuple(np.asarray(v, dtype=float) for v in named.values())


def _failed_all(name: str, message: str, dtype: str) -> Report:
    subs = tuple(SubCheck(s, False, message) for s in SUBCHECKS)
    return Report(name, subs, dtype, tolerance("training", dtype))
