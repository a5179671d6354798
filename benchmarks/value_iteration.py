"""Value-iteration sweeps/s on 64×64 and 256×256 grid-worlds: priorlib vs pymdptoolbox, measured in one run.

priorlib runs twice: the generic solver (``value_iteration``, a compiled sweep over a CSR copy of P, any
finite MDP) and the grid-world stencil (``grid_value_iteration``, no P at all). The generic solver and
pymdptoolbox get the same sparse MDP (P as per-action CSR matrices, R of shape (S, A)). The baseline is
pymdptoolbox's ValueIteration.run() (its per-sweep loop: A sparse mat-vecs, argmax, span); when
pymdptoolbox is not importable, a plain-Python-loop reference on the 64×64 grid stands in. Prints one
JSON line.
"""

from __future__ import annotations

import json
import sys
import time
import warnings

import numpy as np

from priorlib.mdp import open_gridworld
from priorlib.mdp.dp import bellman_residual, value_iteration
from priorlib.mdp.grid_solver import grid_value_iteration

SWEEPS = {64: 400, 256: 60}


def best_of(fn, repeats: int = 3) -> float:
    """Smallest wall time of ``repeats`` calls."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def priorlib_sweeps(solve, problem, n: int) -> float:
    """Sweeps/s of a priorlib solver (``value_iteration`` or ``grid_value_iteration``) run for exactly ``n`` sweeps."""
    def run():
        try:
            solve(problem, tol=1e-300, max_sweeps=n)
        except RuntimeError:
            pass  # ran its n sweeps without reaching the (unreachable) tolerance
    return n / best_of(run)


def toolbox_instance(mdp, n: int):
    """A pymdptoolbox ValueIteration over ``mdp`` with its own run() loop, set to run exactly ``n`` sweeps.

    Its constructor validates P with ``matrix.sum(axis=1) - ones(S)``, which under numpy 2 broadcasts a
    sparse matrix's (S, 1) np.matrix sum into an S×S dense array (32 GiB at 256×256), and its iteration
    bound is O(S²). Where the constructor fails we build the object with the same attributes it would
    set (S, A, P as per-action CSR, R per action, discount) and time the unchanged run() loop.
    Returns the instance, the constructor's seconds (None if it failed) and the failure text.
    """
    import mdptoolbox.mdp

    P, R = mdp.toolbox_arrays()
    t0 = time.perf_counter()
    try:
        vi = mdptoolbox.mdp.ValueIteration(P, R, mdp.gamma, epsilon=1e-12, max_iter=n)
        setup, failure = time.perf_counter() - t0, None
    except MemoryError as e:
        setup, failure = None, f"constructor failed: {type(e).__name__}: {str(e)[:90]}"
        vi = object.__new__(mdptoolbox.mdp.ValueIteration)
        vi.S, vi.A, vi.discount, vi.epsilon = mdp.n_states, mdp.n_actions, mdp.gamma, 1e-12
        vi.P = tuple(P)
        vi.R = tuple(np.ascontiguousarray(R[:, a]) for a in range(mdp.n_actions))
        vi.verbose, vi.time, vi.policy = False, None, None
    return vi, setup, failure


def toolbox_sweeps(mdp, n: int) -> tuple[float, float | None, str | None]:
    """Sweeps/s of pymdptoolbox ValueIteration.run() for exactly ``n`` sweeps (plus setup seconds, failure)."""
    vi, setup, failure = toolbox_instance(mdp, n)

    def run():
        vi.V = np.zeros(mdp.n_states)
        vi.iter = 0
        vi.max_iter = n
        vi.thresh = -1.0  # never stop early: exactly n sweeps
        vi.run()
    rate = n / best_of(run)
    V_ours = np.zeros(mdp.n_states)
    for _ in range(n):
        V_ours = mdp.backup(V_ours).max(axis=1)
    if not np.allclose(np.asarray(vi.V).ravel(), V_ours, atol=1e-9):
        raise AssertionError("pymdptoolbox and priorlib disagree after the same number of sweeps")
    return rate, setup, failure


def python_loop_sweeps(mdp, n: int) -> float:
    """Sweeps/s of a plain-Python-loop value iteration (the fallback reference)."""
    S, A = mdp.n_states, mdp.n_actions
    stack = mdp.stack.tocsr()
    succ = [[(stack.indices[stack.indptr[a * S + s]:stack.indptr[a * S + s + 1]],
              stack.data[stack.indptr[a * S + s]:stack.indptr[a * S + s + 1]]) for a in range(A)] for s in range(S)]
    R = mdp.reward.tolist()

    def run():
        V = [0.0] * S
        for _ in range(n):
            V = [max(R[s][a] + mdp.gamma * sum(p * V[j] for j, p in zip(*succ[s][a])) for a in range(A))
                 for s in range(S)]
    return n / best_of(run, repeats=1)


def main() -> None:
    warnings.filterwarnings("ignore", module="mdptoolbox")
    out: dict[str, object] = {"benchmark": "value_iteration", "unit": "sweeps/s", "python": sys.version.split()[0]}
    try:
        import mdptoolbox  # noqa: F401
        baseline = "pymdptoolbox.ValueIteration"
    except ImportError:
        baseline = "plain-python loop"
    out["baseline"] = baseline
    for size, n in SWEEPS.items():
        grid = open_gridworld(size)
        mdp = grid.to_mdp(sparse=True)
        ours = priorlib_sweeps(value_iteration, mdp, n)
        stencil = priorlib_sweeps(grid_value_iteration, grid, n)
        row: dict[str, object] = {"states": mdp.n_states, "sweeps_timed": n, "priorlib_csr": round(ours, 1),
                                  "priorlib_grid_stencil": round(stencil, 1)}
        if baseline.startswith("pymdptoolbox"):
            base, setup, failure = toolbox_sweeps(mdp, n)
            row["baseline_setup_s"] = None if setup is None else round(setup, 3)
            if failure:
                row["baseline_note"] = failure + "; timed its run() loop on an object built without it"
        else:
            base = python_loop_sweeps(mdp, max(2, n // 100))
        row["baseline"] = round(base, 1)
        row["speedup_csr"] = round(ours / base, 2)
        row["speedup_grid_stencil"] = round(stencil / base, 2)
        res, res_grid = value_iteration(mdp, tol=1e-8), grid_value_iteration(grid, tol=1e-8)
        row["solve_sweeps_to_1e-8"] = res.iterations
        row["solve_residual"] = float(f"{bellman_residual(mdp, res.V):.2e}")
        row["stencil_matches_csr"] = bool(np.allclose(res.V, res_grid.V, atol=1e-7))
        out[f"{size}x{size}"] = row
    print(json.dumps(out))


if __name__ == "__main__":
    main()
