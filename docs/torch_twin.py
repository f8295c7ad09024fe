"""A PyTorch twin of :meth:`curiousq.agents.Agent.update`, for testing one against the other.

The docs page ``docs/guide/testing-your-own.md`` explains it step by step;
``tests/test_torch_examples.py`` checks that three float64 updates of the twin
and of the library leave the same parameters, and
``benchmarks/bench_agent.py`` times the two. It covers the ``improved``
preset's components: Double DQN target, dueling head with max aggregation,
prioritized replay (the agent's own, shared), the ICM with the identity
feature map, eq. 20's reward mix and a target copy every
``target_replace_iter`` learning steps.

How curiousq's parameters map onto PyTorch's
---------------------------------------------
- ``curiousq.nn.Linear`` computes ``x @ W + b`` with ``W`` of shape
  ``(n_in, n_out)``; ``torch.nn.Linear`` computes ``x @ weight.T + bias``, so
  ``weight = W.T``.
- The dueling head keeps the value and advantage heads in one layer,
  ``head.streams``: column 0 of ``W`` is the value head, columns 1.. the
  advantage head. A PyTorch twin with one ``Linear(hidden, 1 + n_actions)``
  takes it as it is; one with two layers takes ``W[:, :1]`` and ``W[:, 1:]``.
- The names: ``trunk.0`` and ``trunk.2`` (the ReLUs are ``trunk.1`` and
  ``trunk.3``), ``head.streams``; the ICM's ``forward.0``, ``forward.2``,
  ``inverse.0``, ``inverse.2``.

Only the ``torch`` import is optional: it happens inside
:func:`torch_update_factory`.
"""

from __future__ import annotations

import numpy as np


def torch_update_factory(agent):
    """The agent's update in PyTorch, starting from the agent's weights and sharing its replay."""
    import torch

    torch.set_num_threads(1)
    tdt = torch.float64 if agent.dtype == np.float64 else torch.float32
    cfg, icm = agent.config, agent.icm
    n_in, n_act, f = agent.obs_dim, agent.n_actions, icm.feature_dim

    class Dueling(torch.nn.Module):
        def __init__(self) -> None:
            super().__init__()
            self.l0 = torch.nn.Linear(n_in, cfg.hidden[0])
            self.l1 = torch.nn.Linear(cfg.hidden[0], cfg.hidden[1])
            self.head = torch.nn.Linear(cfg.hidden[1], 1 + n_act)  # [V | A] like ours

        def forward(self, x):
            h = torch.relu(self.l1(torch.relu(self.l0(x))))
            out = self.head(h)
            v, a = out[:, :1], out[:, 1:]
            return v + a - a.max(dim=1, keepdim=True).values

    def mlp(n0, n1, n2):
        return torch.nn.Sequential(
            torch.nn.Linear(n0, n1), torch.nn.ReLU(), torch.nn.Linear(n1, n2)
        )

    online, target = Dueling().to(tdt), Dueling().to(tdt)
    fwd = mlp(f + n_act, cfg.icm_hidden, f).to(tdt)
    inv = mlp(2 * f, cfg.icm_hidden, n_act).to(tdt)

    def q_layers(net):
        return [net.l0, net.l1, net.head]

    def icm_layers():
        return [fwd[0], fwd[2], inv[0], inv[2]]

    def load(layers, params, names):
        with torch.no_grad():
            for layer, name in zip(layers, names, strict=True):
                layer.weight.copy_(torch.from_numpy(params[f"{name}.W"].T.copy()))
                layer.bias.copy_(torch.from_numpy(params[f"{name}.b"].copy()))

    q_names = ["trunk.0", "trunk.2", "head.streams"]
    icm_names = ["forward.0", "forward.2", "inverse.0", "inverse.2"]
    load(q_layers(online), agent.online.parameters(), q_names)
    load(q_layers(target), agent.target.parameters(), q_names)
    load(icm_layers(), icm.networks.parameters(), icm_names)
    q_opt = torch.optim.Adam(online.parameters(), lr=cfg.lr)
    icm_opt = torch.optim.Adam([*fwd.parameters(), *inv.parameters()], lr=icm.optimizer.lr)
    eye = torch.eye(n_act, dtype=tdt)
    state = {"learn_steps": agent.learn_steps}

    def update() -> float:
        batch, idx, w = agent.replay.sample(cfg.batch_size)
        s, s2 = torch.from_numpy(batch.obs), torch.from_numpy(batch.next_obs)
        a = torch.from_numpy(batch.action)
        # ICM: curiosity reward (eq. 23) and one Adam step on (1 - beta) L_I + beta L_F
        pred = fwd(torch.cat([s, eye[a]], dim=1))
        sq = ((pred - s2) ** 2).sum(dim=1)
        r_int = (0.5 * icm.eta * sq).detach()
        l_f = 0.5 * sq.mean()
        l_i = torch.nn.functional.cross_entropy(inv(torch.cat([s, s2], dim=1)), a)
        icm_opt.zero_grad()
        ((1.0 - icm.beta) * l_i + icm.beta * l_f).backward()
        icm_opt.step()
        # Q: eq. 20 reward, Double-DQN target, weighted TD loss
        r = cfg.e_scale * torch.from_numpy(batch.reward).to(torch.float64) + cfg.i_scale * r_int
        not_done = torch.from_numpy(~batch.terminated).to(torch.float64)
        with torch.no_grad():
            a_star = online(s2).argmax(dim=1, keepdim=True)
            q_next = target(s2).gather(1, a_star).squeeze(1).to(torch.float64)
            y = r + cfg.gamma * not_done * q_next
        q = online(s).gather(1, a[:, None]).squeeze(1)
        td = q - y.to(tdt)
        loss = (torch.from_numpy(w) * 0.5 * td**2).mean()
        q_opt.zero_grad()
        loss.backward()
        q_opt.step()
        agent.replay.update_priorities(idx, td.detach().numpy())
        state["learn_steps"] += 1
        if state["learn_steps"] % cfg.target_replace_iter == 0:
            target.load_state_dict(online.state_dict())
        return float(loss.detach())

    def parameters() -> dict[str, np.ndarray]:
        """Torch's parameters in curiousq's layout and names."""
        out = {}
        for layers, names in ((q_layers(online), q_names), (icm_layers(), icm_names)):
            for layer, name in zip(layers, names, strict=True):
                out[f"{name}.W"] = layer.weight.detach().numpy().T
                out[f"{name}.b"] = layer.bias.detach().numpy()
        return out

    return update, parameters
