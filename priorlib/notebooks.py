"""Committed-notebook hygiene: keep only the outputs that nbval is told to check, also when a reader saves a
notebook in JupyterLab (:data:`strip_on_save`, the ``FileContentsManager.pre_save_hook`` of
``jupyter_server_config.py``)."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import nbformat

from priorlib.paths import NOTEBOOKS_DIR

CHECK_TAG = "nbval-check-output"
#: cell metadata that JupyterLab writes as a reader works (timings, scrolled or collapsed outputs), never committed
VOLATILE_CELL_METADATA = ("execution", "scrolled", "collapsed", "jupyter")


def adopt_checked_outputs(notebook: Path, executed: Path) -> int:
    """Clear every output of ``notebook`` except tagged cells, which take their outputs from ``executed``.

    Cells are matched by source, so papermill's injected-parameters cell is ignored. Returns how many
    checked cells received outputs; ValueError names a tagged cell that the executed copy lacks.
    """
    nb = nbformat.read(notebook, as_version=4)
    ran = nbformat.read(executed, as_version=4)
    by_source = {c.source: c for c in ran.cells if c.cell_type == "code"}
    adopted = 0
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        cell.execution_count = None
        if CHECK_TAG in cell.metadata.get("tags", []):
            if cell.source not in by_source:
                raise ValueError(f"tagged cell {i} of {notebook.name} is not in the executed copy {executed}")
            cell.outputs = by_source[cell.source].outputs
            adopted += 1
            cell.execution_count = adopted  # nbval refuses a checked cell that looks unrun
            for out in cell.outputs:
                if "execution_count" in out:
                    out["execution_count"] = adopted
        else:
            cell.outputs = []
    nbformat.write(nb, notebook)
    return adopted


def strip_outputs(nb: Any, committed: Any | None) -> None:
    """Make the notebook ``nb`` (a dict) what the repository commits, in place: no outputs and no execution counts
    except in the nbval-checked cells, which keep the ``committed`` copy's outputs (matched by source; cleared if
    the reader changed the cell); no volatile cell metadata; the committed notebook-level metadata (JupyterLab
    adds the running kernel's language version and the widgets' state)."""
    kept = {c["source"]: c for c in committed["cells"] if c["cell_type"] == "code"} if committed else {}
    for cell in nb["cells"]:
        for key in VOLATILE_CELL_METADATA:
            cell.get("metadata", {}).pop(key, None)
        if cell["cell_type"] != "code":
            continue
        old = kept.get(cell["source"]) if CHECK_TAG in cell.get("metadata", {}).get("tags", []) else None
        cell["outputs"] = old["outputs"] if old else []
        cell["execution_count"] = old["execution_count"] if old else None
    if committed is not None:
        nb["metadata"] = committed["metadata"]
        nb["nbformat"], nb["nbformat_minor"] = committed["nbformat"], committed["nbformat_minor"]


def save_hook(folder: Path) -> Any:
    """A Jupyter ``pre_save_hook`` that strips (:func:`strip_outputs`) every notebook saved into ``folder``, so that
    running and saving a chapter in JupyterLab leaves ``git status`` clean but for the cells the reader changed;
    notebooks saved elsewhere (a copy in the reader's own folder) keep their outputs. Its ``folder`` attribute
    says where it acts."""
    folder = Path(folder).resolve()

    def strip_on_save(model: dict[str, Any], path: str, contents_manager: Any, **kwargs: Any) -> None:
        if model.get("type") != "notebook" or model.get("content") is None:
            return
        os_path = Path(contents_manager.root_dir, path.lstrip("/")).resolve()
        if os_path.parent != folder:
            return
        committed = nbformat.read(os_path, as_version=4) if os_path.exists() else None
        strip_outputs(model["content"], committed)

    strip_on_save.folder = folder  # type: ignore[attr-defined]
    return strip_on_save


#: the hook for the repository's ``notebooks/`` (``jupyter_server_config.py`` sets it)
strip_on_save = save_hook(NOTEBOOKS_DIR)


PUBLISHED_TAG = "published-figure"
_FIGURE_KEY = re.compile(r"""FIG\[["']([^"']+)["']\]""")


def published_figure_source(chapter: str, files: list[tuple[str, str]]) -> str:
    """The markdown that shows a cell's published figures: ``files`` are (figure key, file name) pairs of
    ``figures/<chapter>/``."""
    paths = ", ".join(f"`figures/{chapter}/{f}`" for _, f in files)
    images = "\n\n".join(f"![{key} as published](../figures/{chapter}/{f})" for key, f in files)
    return (f"*As published (the `default` run; {paths}). The cell above draws it again at the profile this "
            f"notebook runs at.*\n\n{images}")


def add_published_figures(notebook: Path, chapter: str, figure_names: dict[str, str]) -> int:
    """Put, after every code cell that draws a figure (``FIG["key"]``), a markdown cell showing the published figure
    (tagged :data:`PUBLISHED_TAG`, so that a reader sees it before running); cells of figures no longer drawn go.
    Idempotent; returns how many such cells the notebook has."""
    nb = nbformat.read(notebook, as_version=4)
    cells = [c for c in nb.cells if PUBLISHED_TAG not in c.metadata.get("tags", [])]
    out, n = [], 0
    for cell in cells:
        out.append(cell)
        keys = _FIGURE_KEY.findall(cell.source) if cell.cell_type == "code" else []
        files = [(k, figure_names[k]) for k in dict.fromkeys(keys) if k in figure_names]
        if files:
            md = nbformat.v4.new_markdown_cell(published_figure_source(chapter, files))
            md.metadata["tags"] = [PUBLISHED_TAG]
            old = next((c for c in nb.cells if PUBLISHED_TAG in c.metadata.get("tags", [])
                        and c.source == md.source), None)
            if old is not None:
                md.id = old.id                          # an unchanged cell keeps its id: rerunning changes nothing
            out.append(md)
            n += 1
    nb.cells = out
    nbformat.write(nb, notebook)
    return n
