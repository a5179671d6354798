"""The companion as a static site to read without running: the claims report as its front page, one page per
chapter from the notebook executed at a profile (``python -m priorlib book``; ``make book`` for the published
``default`` results, executed in the figures-only mode, so nothing is recomputed).

The pages are self-contained HTML (nbconvert's lab template, figures and the notebooks' published-figure images
embedded); the front page links the figures and results of the repository it was built in."""

from __future__ import annotations

import html
import os
import re
from collections.abc import Sequence
from pathlib import Path

from priorlib.report.files import atomic_write_bytes

STYLE = """body { font-family: system-ui, sans-serif; max-width: 1200px; margin: 2em auto; padding: 0 1em; }
table { border-collapse: collapse; font-size: 0.9em; } th, td { border: 1px solid #ccc; padding: 0.25em 0.5em;
vertical-align: top; } nav a { margin-right: 1em; }"""


def chapter_page(executed: Path) -> str:
    """One executed notebook as a self-contained HTML page: its outputs' images and the images its markdown links
    (paths relative to ``notebooks/``, where the notebook lives) embedded."""
    import nbformat
    from nbconvert import HTMLExporter

    from priorlib.paths import NOTEBOOKS_DIR, REPO_ROOT

    nb = nbformat.read(executed, as_version=4)
    up = os.path.relpath(REPO_ROOT, NOTEBOOKS_DIR).replace(os.sep, "/") + "/"
    for cell in nb.cells:                 # nbconvert embeds only files below its path: link from the repository root
        if cell.cell_type == "markdown":
            cell.source = cell.source.replace(f"]({up}", "](")
    exporter = HTMLExporter(template_name="lab", embed_images=True)
    body, _ = exporter.from_notebook_node(nb, resources={"metadata": {"path": str(REPO_ROOT)}})
    return body


def front_page(report: Path, pages: Sequence[tuple[str, str]], book_dir: Path) -> str:
    """The claims report (markdown) as HTML, its links resolved against the report's folder, with a list of the
    chapter pages (``pages``: (title, file name in ``book_dir``))."""
    import mistune

    base = os.path.relpath(report.parent, book_dir).replace(os.sep, "/") + "/"
    back = os.path.relpath(book_dir, report.parent).replace(os.sep, "/")
    nav = "".join(f'<a href="{back}/{html.escape(f)}">{html.escape(t)}</a>' for t, f in pages)
    body = mistune.html(report.read_text())
    return (f'<!DOCTYPE html>\n<html><head><meta charset="utf-8"><base href="{html.escape(base)}">'
            f"<title>priorlib — the companion</title><style>{STYLE}</style></head>"
            f"<body><nav><b>Chapters:</b> {nav}</nav>{body}</body></html>\n")


def build_book(executed: dict[str, tuple[str, Path]], report: Path, book_dir: Path) -> Path:
    """Write ``book_dir/index.html`` (the front page from ``report``) and one page per chapter (``executed``: chapter
    key → (title, executed notebook)). A chapter whose executed notebook is missing raises FileNotFoundError naming
    it. Returns the front page's path."""
    missing = [f"{k} ({p})" for k, (_, p) in executed.items() if not Path(p).is_file()]
    if missing:
        raise FileNotFoundError(f"no executed notebook for {', '.join(missing)}: run the chapter first")
    if not report.is_file():
        raise FileNotFoundError(f"no claims report {report}: python -m priorlib report builds it")
    book_dir.mkdir(parents=True, exist_ok=True)
    pages: list[tuple[str, str]] = []
    for key, (title, path) in executed.items():
        name = f"{key}.html"
        atomic_write_bytes(book_dir / name, chapter_page(Path(path)).encode())
        pages.append((title, name))
    index = book_dir / "index.html"
    atomic_write_bytes(index, front_page(report, pages, book_dir).encode())
    return index


def page_images(page: str) -> int:
    """How many embedded PNG images (``<img>`` elements) an HTML page shows."""
    return len(re.findall(r'<img\b[^>]*\bsrc="data:image/png;base64,', page))
