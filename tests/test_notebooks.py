"""Committed notebooks carry no outputs except the cells nbval is told to check."""

from pathlib import Path

import nbformat
import pytest

from priorlib.experiments import CHAPTERS
from priorlib.paths import NOTEBOOKS_DIR

NOTEBOOKS = sorted(NOTEBOOKS_DIR.glob("*.ipynb"))
CHECK_TAG = "nbval-check-output"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_committed_notebook_has_no_outputs_except_checked_cells(path: Path):
    nb = nbformat.read(path, as_version=4)
    assert nb.metadata["kernelspec"]["name"] == "python3"
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        tags = cell.metadata.get("tags", [])
        if CHECK_TAG in tags:
            assert cell.outputs, f"{path.name} cell {i} is tagged {CHECK_TAG} but has no stored output to check"
        else:
            assert not cell.outputs, f"{path.name} cell {i} carries outputs; strip them before committing"
            assert cell.execution_count is None, f"{path.name} cell {i} carries an execution count"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_parameters_cell_holds_literals_only(path: Path):
    import ast
    nb = nbformat.read(path, as_version=4)
    cells = [c for c in nb.cells if "parameters" in c.metadata.get("tags", [])]
    assert len(cells) == 1, f"{path.name} needs exactly one cell tagged 'parameters'"
    for node in ast.parse(cells[0].source).body:
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            continue
        assert isinstance(node, ast.Assign), f"{path.name}: parameters cell may only assign"
        if node.targets[0].id == "profile":
            assert "PRIORLIB_PROFILE" in ast.unparse(node.value)
        else:
            ast.literal_eval(node.value)


def test_every_registered_chapter_has_its_notebook():
    for spec in CHAPTERS.values():
        assert spec.notebook_path.exists(), spec.notebook


@pytest.mark.parametrize("key", sorted(CHAPTERS))
def test_every_published_figure_shows_beside_the_cell_that_draws_it(key: str, tmp_path: Path):
    import importlib
    import re
    import shutil

    from priorlib.notebooks import PUBLISHED_TAG, add_published_figures
    from priorlib.paths import REPO_ROOT

    spec = CHAPTERS[key]
    names = importlib.import_module(spec.module).FIGURE_NAMES
    copy = tmp_path / spec.notebook_path.name
    shutil.copy(spec.notebook_path, copy)
    add_published_figures(copy, key, names)
    assert copy.read_bytes() == spec.notebook_path.read_bytes(), \
        f"run priorlib.notebooks.add_published_figures on {spec.notebook_path.name} (its figure cells are out of date)"
    nb = nbformat.read(spec.notebook_path, as_version=4)
    shown = {}
    for i, cell in enumerate(nb.cells):
        if PUBLISHED_TAG in cell.metadata.get("tags", []):
            assert i > 0 and nb.cells[i - 1].cell_type == "code" and "FIG[" in nb.cells[i - 1].source
            for fig, path in re.findall(r"!\[(\S+) as published\]\(\.\./([^)]+)\)", cell.source):
                shown[fig] = path
    assert set(shown) == set(names)
    for fig, path in shown.items():
        assert path == f"figures/{key}/{names[fig]}" and (REPO_ROOT / path).is_file(), path
