"""Experience replay: a uniform ring buffer, a sum tree and prioritized replay.

- :class:`ReplayBuffer`: preallocated ring buffer, seeded uniform sampling;
  ``sample(B)`` returns a :class:`Batch`.
- :class:`SumTree`: the textbook binary sum tree, priorities in the leaves and
  sums above; batched update, descent and stratified sampling.
- :class:`WideSumTree`: the same with 32 children per node and a wide root,
  much faster in NumPy; prioritized replay uses it.
- :class:`PrioritizedReplay`: proportional prioritized replay (Schaul et al.
  2016) over a ``ReplayBuffer`` and a ``WideSumTree``; ``sample(B)`` returns
  ``(batch, indices, weights)``, then ``update_priorities(indices, td_errors)``.
- :func:`priority`, :func:`importance_weights`, :func:`annealed_beta`: the
  formulas on their own, to test other implementations against.
"""

from curiousq.replay.buffer import Batch, ReplayBuffer
from curiousq.replay.prioritized import (
    PrioritizedReplay,
    annealed_beta,
    importance_weights,
    priority,
)
from curiousq.replay.sumtree import SumTree
from curiousq.replay.wide_sumtree import WideSumTree

__all__ = [
    "Batch",
    "PrioritizedReplay",
    "ReplayBuffer",
    "SumTree",
    "WideSumTree",
    "annealed_beta",
    "importance_weights",
    "priority",
]
