"""Tables and notes for notebooks: plain text (print, papermill logs, nbval, the tests) that renders in JupyterLab as
HTML, its tables as tables.

:class:`RichText` is a ``str``: its value is exactly the fixed-width text, deterministic, so nbval and the tests read
it as before; in a notebook, shown with ``display`` (or as a cell's last value), JupyterLab draws its HTML form.
``text_table(...) + "\\nnote"`` keeps both forms (the sum of rich and plain text is rich)."""

from __future__ import annotations

import html
import re
from collections.abc import Iterable, Sequence
from typing import Any

#: what a reader sees where a number is missing (no success to average, no run): never ``nan``
MISSING = "–"
_NAN = re.compile(r"(?<![\w.])[-+]?nan(?!\w)")


class RichText(str):
    """Text with an HTML form: a sequence of fragments, each its plain text and its HTML. ``str(t)`` is the
    concatenated plain text; ``t._repr_html_()`` the fragments' HTML; adding plain or rich text appends a fragment."""

    fragments: tuple[tuple[str, str], ...]

    def __new__(cls, fragments: Iterable[tuple[str, str]]) -> RichText:
        fragments = tuple((str(p), str(h)) for p, h in fragments)
        obj = super().__new__(cls, "".join(p for p, _ in fragments))
        obj.fragments = fragments
        return obj

    @classmethod
    def of(cls, text: str) -> RichText:
        """``text`` itself if rich, else one fragment of plain text (HTML: its paragraphs, wrapped)."""
        return text if isinstance(text, RichText) else cls([(text, paragraphs_html(text))])

    def __add__(self, other: Any) -> Any:
        if not isinstance(other, str):
            return NotImplemented
        return RichText(self.fragments + RichText.of(other).fragments)

    def __radd__(self, other: Any) -> Any:
        if not isinstance(other, str):
            return NotImplemented
        return RichText(RichText.of(other).fragments + self.fragments)

    def __reduce__(self) -> Any:
        return RichText, (self.fragments,)

    def _repr_html_(self) -> str:
        return '<div class="priorlib-text">' + "".join(h for _, h in self.fragments) + "</div>"

    def _repr_pretty_(self, p: Any, cycle: bool) -> None:     # IPython's text/plain form: the text, not its repr
        p.text(str(self))


def join(separator: str, parts: Iterable[str]) -> RichText:
    """``separator.join(parts)`` that keeps the rich parts' HTML."""
    out = RichText([])
    for i, part in enumerate(parts):
        out = out + (separator + part if i else part)
    return out


def paragraphs_html(text: str) -> str:
    """Plain text as HTML: blank-line separated paragraphs, line breaks kept, long lines wrapped."""
    blocks = [b.strip("\n") for b in re.split(r"\n\s*\n", text)]
    return "".join(f'<p style="white-space: pre-wrap; margin: 0.3em 0">{html.escape(b)}</p>' for b in blocks if b)


def no_nan(cell: str) -> str:
    """A table cell without ``nan``: :data:`MISSING` when every number in it is missing, else each ``nan`` → ``–``."""
    if not _NAN.search(cell):
        return cell
    rest = _NAN.sub("", cell)
    return _NAN.sub(MISSING, cell) if re.search(r"\d", rest) else MISSING


def _cell_html(value: str | Sequence[str]) -> str:
    if isinstance(value, str):
        return html.escape(value)
    return "<ul style=\"margin: 0; padding-left: 1.2em\">" + "".join(f"<li>{html.escape(v)}</li>" for v in value) + "</ul>"


def split_top_level(text: str, separator: str = "; ") -> list[str]:
    """``text`` split at ``separator`` outside parentheses and brackets (a list item keeps its own "; ")."""
    parts, depth, start, i = [], 0, 0, 0
    while i < len(text):
        ch = text[i]
        if ch in "([":
            depth += 1
        elif ch in ")]" and depth:
            depth -= 1
        if depth == 0 and text.startswith(separator, i):
            parts.append(text[start:i])
            start = i = i + len(separator)
            continue
        i += 1
    return [p.strip() for p in parts + [text[start:]] if p.strip()]


def _numeric(cells: Sequence[Any]) -> bool:
    """Whether a column reads as numbers (most of its cells start with a digit, a sign or the missing mark)."""
    texts = [c for c in cells if isinstance(c, str) and c not in ("", MISSING, "—", "-")]
    return bool(texts) and sum(bool(re.match(r"[-+−~≤≥<>]?\s?[\d.]", c)) for c in texts) >= len(texts) / 2


def html_table(header: Sequence[str], rows: Sequence[Sequence[str | Sequence[str]]], align: str) -> str:
    """An HTML table; a cell that is a sequence of strings renders as a list. A column aligned right in the text
    that holds words (an agent's name) is left-aligned in HTML."""
    side = {"<": "left", ">": "right"}
    align = "".join(a if a == "<" or _numeric([r[i] for r in rows]) else "<" for i, a in enumerate(align))

    def row(cells: Sequence[Any], tag: str) -> str:
        return "<tr>" + "".join(f'<{tag} style="text-align: {side[a]}">{_cell_html(c)}</{tag}>'
                                for c, a in zip(cells, align)) + "</tr>"

    return ('<table class="priorlib-table"><thead>' + row(header, "th") + "</thead><tbody>"
            + "".join(row(r, "td") for r in rows) + "</tbody></table>")


def text_table(header: Sequence[str], rows: Sequence[Sequence[Any]], formats: Sequence[str] | None = None,
               align: str | None = None) -> RichText:
    """A fixed-width text table that renders as an HTML table: ``formats`` per column (format specs such as
    ``".3f"``; ``""`` for str()); ``align`` one of ``<`` / ``>`` per column (default: first column left, the rest
    right). A missing value (None, NaN) shows as :data:`MISSING`."""
    n = len(header)
    formats = list(formats) if formats is not None else [""] * n
    align = align or "<" + ">" * (n - 1)
    if len(formats) != n or len(align) != n or any(a not in "<>" for a in align):
        raise ValueError(f"need one format and one of '<'/'>' per column ({n}), got {formats} and {align!r}")
    cells = []
    for row in rows:
        if len(row) != n:
            raise ValueError(f"row {list(row)} has {len(row)} cells, the header {n}")
        cells.append([MISSING if v is None else no_nan(format(v, f) if f else str(v)) for v, f in zip(row, formats)])
    widths = [max([len(h)] + [len(r[i]) for r in cells]) for i, h in enumerate(header)]

    def line(values: Sequence[str]) -> str:
        return "  ".join(f"{v:{a}{w}}" for v, a, w in zip(values, align, widths)).rstrip()

    plain = "\n".join([line(header)] + [line(r) for r in cells])
    return RichText([(plain, html_table(header, cells, align))])
