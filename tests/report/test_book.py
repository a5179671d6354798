"""The static site: built from executed notebooks and the claims report, every figure on its chapter's page."""

from __future__ import annotations

import importlib
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

from priorlib.experiments import CHAPTERS
from priorlib.paths import REPO_ROOT
from priorlib.report.book import build_book, front_page, page_images


def test_a_missing_executed_notebook_or_report_is_named(tmp_path: Path):
    report = tmp_path / "README.md"
    with pytest.raises(FileNotFoundError, match=r"ch05 \("):
        build_book({"ch05": ("Chapter 5", tmp_path / "nope.ipynb")}, report, tmp_path / "book")
    nb = tmp_path / "x.ipynb"
    nbformat.write(nbformat.v4.new_notebook(), nb)
    with pytest.raises(FileNotFoundError, match="no claims report"):
        build_book({"ch05": ("Chapter 5", nb)}, report, tmp_path / "book")


def test_the_front_page_resolves_the_reports_links_against_its_folder(tmp_path: Path):
    figures = tmp_path / "figures"
    figures.mkdir()
    report = figures / "README.md"
    report.write_text("# Claims\n\n| id | verdict |\n|---|---|\n| `5.x` | [fig](ch05/a.png) |\n")
    page = front_page(report, [("Chapter 5", "ch05.html")], tmp_path / "book")
    assert '<base href="../figures/">' in page and "<table>" in page and 'href="ch05/a.png"' in page
    assert 'href="../book/ch05.html"' in page            # the chapter links survive the base


def test_the_smoke_book_of_chapter_2_shows_every_figure(tmp_path: Path):
    """``python -m priorlib book ch02 --profile smoke``: the notebook executed in the figures-only mode over the smoke
    results, its page with every figure drawn and every published figure beside it, the claims report in front."""
    run = [sys.executable, "-m", "priorlib"]
    subprocess.run(run + ["run", "ch02", "--profile", "smoke"], cwd=REPO_ROOT, check=True, capture_output=True)
    out = subprocess.run(run + ["book", "ch02", "--profile", "smoke", "--out", str(tmp_path / "book")],
                         cwd=REPO_ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-2000:]
    index = (tmp_path / "book" / "index.html").read_text()
    assert "<table>" in index and "2.algos" in index and "ch02.html" in index
    page = (tmp_path / "book" / "ch02.html").read_text()
    n_figures = len(importlib.import_module(CHAPTERS["ch02"].module).FIGURE_NAMES)
    assert page_images(page) == 2 * n_figures             # each drawn at smoke, and each as published
    assert "Traceback" not in page and "nan ±" not in page
