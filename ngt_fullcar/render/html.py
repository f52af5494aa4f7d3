"""HTML pages from Jinja2 templates (autoescaped), self-contained with their PNGs.

A page is a plain structure: a title, the command that wrote it, and sections; each
section has an ``id`` (its anchor), a ``title``, ``blocks`` and optional
``children`` (sub-sections, e.g. one per case). A block is one of

* ``{"kind": "text", "text": "..."}`` - a paragraph (escaped);
* ``{"kind": "table", "header": [...], "rows": [[...]], "caption": "...", "align": "lrr"}``;
* ``{"kind": "figure", "src": "x.png", "caption": "..."}`` (``src`` relative to the page);
* ``{"kind": "list", "items": ["...", ...]}``.

The navigation lists every section and child, so any figure is two clicks away.
"""

from __future__ import annotations

from datetime import datetime, timezone
from pathlib import Path

from jinja2 import Environment, PackageLoader, StrictUndefined, select_autoescape

from ..io import atomic_write_text

ENV = Environment(loader=PackageLoader("ngt_fullcar", "render/templates"),
                  autoescape=select_autoescape(["html", "j2"], default=True),
                  undefined=StrictUndefined, trim_blocks=True, lstrip_blocks=True)


def text(t: str) -> dict:
    return {"kind": "text", "text": t}


def table(header: list, rows: list[list], caption: str = "", align: str = "") -> dict:
    """A table block (every cell turned into a string).

    Parameters
    ----------
    header : list
        The column headings.
    rows : list of list
        The rows, one cell per column.
    caption : str
        The caption under the table ('' for none).
    align : str
        One letter a column, e.g. ``"lrr"`` ('': the first column left, the others right).
    """
    return {"kind": "table", "header": [str(h) for h in header],
            "rows": [[str(c) for c in r] for r in rows], "caption": caption,
            "align": align or "l" + "r" * (len(header) - 1)}


def figure(src: str | Path, caption: str = "") -> dict:
    return {"kind": "figure", "src": Path(src).name, "caption": caption}


def bullets(items: list[str]) -> dict:
    return {"kind": "list", "items": [str(i) for i in items]}


def section(sid: str, title: str, blocks: list[dict] | None = None,
            children: list[dict] | None = None) -> dict:
    """A section of a page.

    Parameters
    ----------
    sid : str
        Its ``id``, the anchor the navigation links to.
    title : str
        Its heading.
    blocks : list of dict, optional
        Its blocks (``text``, ``table``, ``figure``, ``bullets``); None: none.
    children : list of dict, optional
        Its sub-sections (made by ``section``); None: none.
    """
    return {"id": sid, "title": title, "blocks": blocks or [], "children": children or []}


def render_page(title: str, command: str, sections: list[dict], subtitle: str = "") -> str:
    """The HTML text of a page.

    Parameters
    ----------
    title : str
        The page title.
    command : str
        The command that wrote the page (shown on it).
    sections : list of dict
        The sections (made by ``section``).
    subtitle : str
        A line under the title ('' for none).
    """
    return ENV.get_template("report.html.j2").render(
        title=title, subtitle=subtitle, command=command, sections=sections,
        written=datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"))


def write_page(path: str | Path, title: str, command: str, sections: list[dict],
               subtitle: str = "") -> Path:
    """Write the page (atomically) and return its path.

    Parameters
    ----------
    path : str or Path
        The HTML file to write.
    title : str
        The page title.
    command : str
        The command that wrote the page (shown on it).
    sections : list of dict
        The sections (made by ``section``).
    subtitle : str
        A line under the title ('' for none).
    """
    path = Path(path)
    atomic_write_text(path, render_page(title, command, sections, subtitle))
    return path
