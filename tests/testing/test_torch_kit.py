"""An independent PyTorch implementation passes the kit; with one injected bug it fails, named.

Written here from the equations (not from docs/torch_twin.py): the Double DQN
target, a sum tree on a tensor heap, the dueling network as a module with its
weight-copy functions, and the whole improved step (ICM, eq. 20, Double DQN,
dueling max head, weighted TD loss, torch.optim.Adam, target copy).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from curiousq import testing  # noqa: E402
from curiousq.testing.torch_adapter import TorchNetwork, numpy_function  # noqa: E402

F = torch.nn.functional
torch.set_num_threads(1)


# ------------------------------------------------------------------ the Double DQN target


def double_target(reward, q_online_next, q_target_next, gamma, terminated):
    a_star = q_online_next.argmax(dim=1, keepdim=True)  # torch: the first maximal index
    bootstrap = q_target_next.gather(1, a_star).squeeze(1)
    return reward + gamma * (~terminated).to(reward.dtype) * bootstrap


def max_target_bug(reward, q_online_next, q_target_next, gamma, terminated):
    bootstrap = q_target_next.max(dim=1).values  # the bug: the target network picks too
    return reward + gamma * (~terminated).to(reward.dtype) * bootstrap


@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_the_torch_double_dqn_target_passes(dtype):
    report = testing.check_double_dqn_target(numpy_function(double_target), dtype=dtype)
    assert report.passed, str(report)


def test_the_torch_max_target_is_named():
    report = testing.check_double_dqn_target(numpy_function(max_target_bug))
    assert not report.passed
    assert "the DQN max target" in report.diagnosis, str(report)


# ------------------------------------------------------------------ a sum tree on a tensor heap


class TorchSumTree:
    """Leaves at size..2 size - 1 of a float64 tensor, inner node k = node 2k + node 2k + 1."""

    boundary_goes_right = True

    def __init__(self, capacity):
        self.size = 1 << max(int(capacity) - 1, 0).bit_length()
        self.nodes = torch.zeros(2 * self.size, dtype=torch.float64)

    @property
    def total(self):
        return float(self.nodes[1])

    def update(self, indices, values):
        for i, v in zip(
            torch.as_tensor(indices).tolist(), torch.as_tensor(values).tolist(), strict=True
        ):
            k = self.size + int(i)
            self.nodes[k] = float(v)
            while k > 1:  # later writes of a repeated index overwrite earlier ones
                k //= 2
                self.nodes[k] = self.nodes[2 * k] + self.nodes[2 * k + 1]

    def find(self, prefix_sums):
        q = torch.as_tensor(prefix_sums, dtype=torch.float64).clone()
        k = torch.ones(q.shape[0], dtype=torch.int64)
        while self.size > 1 and int(k[0]) < self.size:
            left = self.nodes[2 * k]
            past = q >= left if self.boundary_goes_right else q > left
            right = past & (self.nodes[2 * k + 1] > 0)  # never into an empty subtree
            q = torch.where(right, q - left, q)
            k = 2 * k + right.to(torch.int64)
        return k - self.size


class LeftOnBoundaryTree(TorchSumTree):
    boundary_goes_right = False


def test_the_torch_sum_tree_passes():
    report = testing.check_sum_tree(TorchSumTree)
    assert report.passed, str(report)


def test_the_torch_sum_tree_with_a_boundary_bug_is_named():
    report = testing.check_sum_tree(LeftOnBoundaryTree)
    assert not report.passed
    assert "a query on a boundary" in report.diagnosis, str(report)


# ------------------------------------------------------------------ the dueling network


class Dueling(torch.nn.Module):
    """A ReLU trunk and one head of 1 + n outputs: [V | A], aggregated by eq. 11."""

    def __init__(self, sizes, n_actions, how="max"):
        super().__init__()
        layers = []
        for n_in, n_out in itertools.pairwise(sizes):
            layers += [torch.nn.Linear(n_in, n_out), torch.nn.ReLU()]
        self.trunk = torch.nn.Sequential(*layers)
        self.head = torch.nn.Linear(sizes[-1], 1 + n_actions)
        self.how = how

    def forward(self, x):
        out = self.head(self.trunk(x))
        v, a = out[:, :1], out[:, 1:]
        if self.how == "max":
            return v + a - a.max(dim=1, keepdim=True).values
        return v + a - a.mean(dim=1, keepdim=True)


def _linears(module):
    """(curiousq name, torch.nn.Linear) pairs of a Dueling module."""
    pairs = [
        (f"trunk.{i}", m) for i, m in enumerate(module.trunk) if isinstance(m, torch.nn.Linear)
    ]
    return [*pairs, ("head.streams", module.head)]


def dueling_copy_in(module, params):
    with torch.no_grad():
        for name, layer in _linears(module):
            layer.weight.copy_(torch.from_numpy(np.ascontiguousarray(params[f"{name}.W"].T)))
            layer.bias.copy_(torch.from_numpy(params[f"{name}.b"].copy()))


def dueling_copy_out(module):
    out = {}
    for name, layer in _linears(module):
        out[f"{name}.W"] = layer.weight.detach().numpy().T.copy()
        out[f"{name}.b"] = layer.bias.detach().numpy().copy()
    return out


def _module(how="max", dtype="float64"):
    module = Dueling((3, 64, 32), 4, how)
    return module.double() if dtype == "float64" else module.float()


@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_the_torch_dueling_module_passes(dtype):
    network = TorchNetwork(_module(dtype=dtype), dueling_copy_in, dueling_copy_out)
    report = testing.check_dueling_network(network, dtype=dtype)
    assert report.passed, str(report)


def test_a_torch_module_of_the_wrong_shape_gets_a_clear_report():
    module = Dueling((3, 64, 32), 5).double()  # five actions where curiousq has four
    report = testing.check_dueling_network(TorchNetwork(module, dueling_copy_in, dueling_copy_out))
    assert not report.passed
    message = report.first_failure.message
    assert "in copy_in; curiousq's parameters are" in message
    assert "'head.streams.W': (32, 5)" in message


def test_the_torch_module_with_the_mean_head_is_named():
    network = TorchNetwork(_module("mean"), dueling_copy_in, dueling_copy_out)
    report = testing.check_dueling_network(network)
    assert not report.passed
    assert "the advantage mean where the max was asked" in report.diagnosis, str(report)


# ------------------------------------------------------------------ the whole improved step


def _mlp(weights, prefix, dtype):
    first, last = weights[f"{prefix}.0.W"], weights[f"{prefix}.2.W"]
    model = torch.nn.Sequential(
        torch.nn.Linear(*first.shape), torch.nn.ReLU(), torch.nn.Linear(*last.shape)
    ).to(dtype)
    with torch.no_grad():
        for i in (0, 2):
            model[i].weight.copy_(torch.from_numpy(weights[f"{prefix}.{i}.W"].T.copy()))
            model[i].bias.copy_(torch.from_numpy(weights[f"{prefix}.{i}.b"].copy()))
    return model


def _mlp_out(model, prefix):
    return {
        f"{prefix}.{i}.{k}": (
            model[i].weight.detach().numpy().T.copy()
            if k == "W"
            else model[i].bias.detach().numpy().copy()
        )
        for i in (0, 2)
        for k in ("W", "b")
    }


class TorchLearner:
    """The improved agent's learning step in PyTorch, from the paper's equations."""

    terminal_mask = True

    def copy_in(self, weights, config):
        self.cfg = config
        self.dtype = torch.float64 if config.dtype == "float64" else torch.float32
        online = weights["online"]
        sizes = [online["trunk.0.W"].shape[0]]
        sizes += [online[f"trunk.{i}.W"].shape[1] for i in (0, 2)]
        self.n_actions = online["head.streams.W"].shape[1] - 1
        self.online = Dueling(sizes, self.n_actions).to(self.dtype)
        self.target = Dueling(sizes, self.n_actions).to(self.dtype)
        dueling_copy_in(self.online, online)
        dueling_copy_in(self.target, weights["target"])
        self.forward_model = _mlp(weights["icm"], "forward", self.dtype)
        self.inverse_model = _mlp(weights["icm"], "inverse", self.dtype)
        self.q_adam = torch.optim.Adam(self.online.parameters(), lr=config.lr)
        icm_parameters = [*self.forward_model.parameters(), *self.inverse_model.parameters()]
        icm_lr = config.lr if config.icm_lr is None else config.icm_lr
        self.icm_adam = torch.optim.Adam(icm_parameters, lr=icm_lr)
        self.updates = 0

    def step(self, batch):
        cfg = self.cfg
        s, s2 = torch.from_numpy(batch["obs"]), torch.from_numpy(batch["next_obs"])
        a, w = torch.from_numpy(batch["action"]), torch.from_numpy(batch["weights"])
        r_e, done = torch.from_numpy(batch["reward"]), torch.from_numpy(batch["terminated"])

        # the ICM: forward model on [s | onehot(a)] (eq. 19), inverse on [s | s'] (eq. 21)
        s2_hat = self.forward_model(torch.cat([s, F.one_hot(a, self.n_actions).to(s.dtype)], 1))
        per_sample = 0.5 * ((s2_hat - s2) ** 2).sum(dim=1)  # eq. 25
        l_inverse = F.cross_entropy(self.inverse_model(torch.cat([s, s2], 1)), a)  # eq. 26
        r_i = cfg.eta * per_sample.detach()  # eq. 23: a reward, no gradient
        self.icm_adam.zero_grad()
        ((1 - cfg.beta) * l_inverse + cfg.beta * per_sample.mean()).backward()
        self.icm_adam.step()

        # eq. 20 (in float64, as curiousq), then the Double DQN target (eq. 3-4)
        reward = cfg.e_scale * r_e.double() + cfg.i_scale * r_i.double()
        with torch.no_grad():
            a_star = self.online(s2).argmax(dim=1, keepdim=True)
            bootstrap = self.target(s2).gather(1, a_star).squeeze(1).double()
            live = (~done).double() if self.terminal_mask else torch.ones_like(reward)
            y = reward + cfg.gamma * live * bootstrap

        # the weighted TD loss (eq. 24) and Adam
        q = self.online(s).gather(1, a[:, None]).squeeze(1)
        td = q - y
        loss = (w * 0.5 * td**2).mean()
        self.q_adam.zero_grad()
        loss.backward()
        self.q_adam.step()

        self.updates += 1
        if self.updates % cfg.target_replace_iter == 0:
            self.target.load_state_dict(self.online.state_dict())
        return td.detach().numpy()

    def copy_out(self):
        return {
            "online": dueling_copy_out(self.online),
            "target": dueling_copy_out(self.target),
            "icm": {
                **_mlp_out(self.forward_model, "forward"),
                **_mlp_out(self.inverse_model, "inverse"),
            },
        }


class NoMaskLearner(TorchLearner):
    terminal_mask = False


@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_the_torch_improved_step_passes(dtype):
    learner = TorchLearner()
    report = testing.check_improved_step(
        learner.step, copy_in=learner.copy_in, copy_out=learner.copy_out, dtype=dtype
    )
    assert report.passed, str(report)


def test_the_torch_step_without_the_terminal_mask_is_named():
    learner = NoMaskLearner()
    report = testing.check_improved_step(
        learner.step, copy_in=learner.copy_in, copy_out=learner.copy_out
    )
    assert not report.passed
    assert "no terminal mask" in report.diagnosis, str(report)


def test_the_helper_runs_torch_implementations_subcheck_by_subcheck():
    learner = TorchLearner()
    mark = testing.parametrize_with_checks(
        {
            "double_dqn_target": numpy_function(double_target),
            "improved_step": (
                learner.step,
                {"copy_in": learner.copy_in, "copy_out": learner.copy_out},
            ),
        }
    )
    for param in mark.args[1]:
        param.values[0]()  # each sub-check passes
