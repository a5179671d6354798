import numpy as np
import pytest

from priorlib.mdp import GridWorld, thesis_gridworld, value_iteration
from priorlib.mdp.grid_solver import grid_value_iteration


@pytest.mark.parametrize("failure", ["stay", "slip"])
@pytest.mark.parametrize("success_prob", [1.0, 0.8, 0.2])
@pytest.mark.parametrize("seed", range(3))
def test_stencil_equals_generic_value_iteration(failure, success_prob, seed):
    rng = np.random.default_rng(seed)
    w, h = int(rng.integers(2, 9)), int(rng.integers(2, 9))
    cells = [(x, y) for x in range(w) for y in range(h)]
    target = cells[rng.integers(len(cells))]
    obstacles = frozenset(c for c in cells if c != target and rng.random() < 0.2)
    g = GridWorld(w, h, target=target, obstacles=obstacles, success_prob=success_prob, failure=failure, gamma=0.93)
    a, b = grid_value_iteration(g, tol=1e-12), value_iteration(g.to_mdp(), tol=1e-12)
    np.testing.assert_allclose(a.V, b.V, atol=1e-9)
    np.testing.assert_allclose(a.Q, b.Q, atol=1e-9)
    assert a.residual < 1e-8


def test_stencil_on_the_thesis_grid():
    r = grid_value_iteration(thesis_gridworld())
    g = thesis_gridworld()
    assert r.V[g.state_of((0, 0))] == pytest.approx(value_iteration(g.to_mdp()).V[g.state_of((0, 0))])
    with pytest.raises(ValueError, match="tol must be > 0"):
        grid_value_iteration(g, tol=0)
