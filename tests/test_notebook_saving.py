"""Saving a notebook in JupyterLab (through Jupyter's contents API, with the repository's pre-save hook) leaves the
repository clean but for what the reader changed in the cells."""

from __future__ import annotations

import runpy
import shutil
import subprocess
from pathlib import Path

import nbformat
import pytest

from priorlib.notebooks import CHECK_TAG, save_hook, strip_on_save
from priorlib.paths import NOTEBOOKS_DIR, REPO_ROOT

pytest.importorskip("jupyter_server")
from jupyter_server.services.contents.filemanager import FileContentsManager  # noqa: E402


def git(repo: Path, *args: str) -> str:
    return subprocess.run(["git", "-C", str(repo), *args], check=True, capture_output=True, text=True).stdout


@pytest.fixture
def repo(tmp_path: Path) -> Path:
    """A git repository holding two of the project's notebooks (one with an nbval-checked cell) in notebooks/ and the
    project's .gitignore."""
    (tmp_path / "notebooks").mkdir()
    for name in ("ch05_continuous_priors.ipynb", "ch07_pirate_hrl.ipynb"):
        shutil.copy(NOTEBOOKS_DIR / name, tmp_path / "notebooks" / name)
    shutil.copy(REPO_ROOT / ".gitignore", tmp_path / ".gitignore")        # Jupyter's checkpoints are ignored
    git(tmp_path, "init", "-q")
    git(tmp_path, "add", "notebooks", ".gitignore")
    git(tmp_path, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "notebooks")
    return tmp_path


def run_in_lab(model: dict) -> dict:
    """What a reader's session adds to a notebook before JupyterLab saves it: outputs and counts in every code cell,
    timing and scroll metadata, the kernel's language version and the widgets' state."""
    nb = model["content"]
    for i, cell in enumerate(nb["cells"]):
        if cell["cell_type"] == "code":
            cell["execution_count"] = i + 1
            cell["outputs"] = [nbformat.v4.new_output("stream", name="stdout", text=f"output of cell {i}\n"),
                               nbformat.v4.new_output("display_data", data={"text/plain": "x", "text/html": "<b>x</b>"})]
            cell["metadata"]["execution"] = {"iopub.execute_input": "2026-12-23T10:00:00Z"}
            cell["metadata"]["scrolled"] = True
    nb["metadata"]["language_info"] = {"name": "python", "version": "3.11.7", "mimetype": "text/x-python"}
    nb["metadata"]["widgets"] = {"application/vnd.jupyter.widget-state+json": {"state": {}, "version_major": 2}}
    return model


def manager(repo: Path) -> FileContentsManager:
    return FileContentsManager(root_dir=str(repo), pre_save_hook=save_hook(repo / "notebooks"))


@pytest.mark.parametrize("name", ["ch05_continuous_priors.ipynb", "ch07_pirate_hrl.ipynb"])
def test_saving_a_run_notebook_leaves_the_repository_clean(repo: Path, name: str):
    cm = manager(repo)
    model = run_in_lab(cm.get(f"notebooks/{name}"))
    cm.save(model, f"notebooks/{name}")
    assert git(repo, "status", "--porcelain") == ""


def test_the_checked_cells_keep_their_committed_outputs(repo: Path):
    cm = manager(repo)
    path = "notebooks/ch07_pirate_hrl.ipynb"
    before = nbformat.read(repo / path, as_version=4)
    checked = [c for c in before.cells if CHECK_TAG in c.metadata.get("tags", [])]
    assert checked and all(c.outputs for c in checked)
    cm.save(run_in_lab(cm.get(path)), path)
    after = nbformat.read(repo / path, as_version=4)
    assert [c.outputs for c in after.cells if CHECK_TAG in c.metadata.get("tags", [])] == [c.outputs for c in checked]


def test_what_the_reader_changed_stays_and_nothing_else(repo: Path):
    cm = manager(repo)
    path = "notebooks/ch05_continuous_priors.ipynb"
    model = run_in_lab(cm.get(path))
    cell = next(c for c in model["content"]["cells"] if "parameters" in c["metadata"].get("tags", []))
    cell["source"] = cell["source"].replace("redo = False", "redo = True")
    cm.save(model, path)
    diff = git(repo, "diff", "--unified=0", "--", path)
    changed = [line for line in diff.splitlines() if line[:1] in "+-" and not line.startswith(("+++", "---"))]
    assert len(changed) == 2 and "redo = False" in changed[0] and "redo = True" in changed[1]


def test_a_copy_saved_outside_the_notebooks_folder_keeps_its_outputs(repo: Path):
    cm = manager(repo)
    model = run_in_lab(cm.get("notebooks/ch05_continuous_priors.ipynb"))
    cm.save(model, "my_run.ipynb")
    saved = nbformat.read(repo / "my_run.ipynb", as_version=4)
    assert sum(bool(c.get("outputs")) for c in saved.cells) == sum(c.cell_type == "code" for c in saved.cells)


def test_the_repositorys_jupyter_config_sets_the_hook():
    class Config:
        def __init__(self):
            self.ContentsManager = type("Section", (), {})()

    c = Config()
    runpy.run_path(str(REPO_ROOT / "jupyter_server_config.py"), init_globals={"get_config": lambda: c})
    assert c.ContentsManager.pre_save_hook == "priorlib.notebooks.strip_on_save"
    cm = FileContentsManager(root_dir=str(REPO_ROOT), pre_save_hook=c.ContentsManager.pre_save_hook)
    assert cm.pre_save_hook is strip_on_save and strip_on_save.folder == NOTEBOOKS_DIR.resolve()
