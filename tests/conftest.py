"""Shared test fixtures."""

import priorlib  # noqa: F401  (first: pins the numerical path before numpy and torch load)

import numpy as np
import pytest


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


#: Test files that share state outside ``tmp_path`` with another file, run in one pytest-xdist worker one after
#: another (``make test`` runs ``--dist loadgroup``): the CLI's override-run test snapshots chapter 2's smoke
#: results, which the chapter 2 notebook and the book test write; the two Ray tests each start a local Ray cluster.
SHARED_STATE_GROUPS = {
    "tests/test_cli.py": "ch02-smoke", "notebooks/ch02_mdp_tabular.ipynb": "ch02-smoke",
    "tests/report/test_book.py": "ch02-smoke",
    "tests/experiments/test_backends.py": "ray", "tests/report/test_executors.py": "ray",
}


def pytest_collection_modifyitems(config, items):
    """Every item joins the xdist group of its file (a notebook's cells must run in order, in one kernel), or the
    group of :data:`SHARED_STATE_GROUPS`; without xdist the marks do nothing."""
    for item in items:
        path = item.nodeid.split("::", 1)[0]
        item.add_marker(pytest.mark.xdist_group(SHARED_STATE_GROUPS.get(path, path)))
