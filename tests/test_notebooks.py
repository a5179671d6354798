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
