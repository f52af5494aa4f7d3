"""Markdown tables and the header every written file carries."""

from __future__ import annotations

from pathlib import Path

from ..io import atomic_write_text


def table(header: list[str], rows: list[list], align: str | None = None) -> list[str]:
    """Lines of a markdown table (cells as given; ``align`` e.g. 'lrr').

    Parameters
    ----------
    header : list of str
        The column headings.
    rows : list of list
        The rows, one cell per column (written with ``str``).
    align : str, optional
        One letter a column: ``l``, ``r`` or ``c``; None: markdown's default.
    """
    sep = ["---"] * len(header)
    if align:
        sep = [{"l": ":---", "r": "---:", "c": ":---:"}[a] for a in align]
    out = ["| " + " | ".join(str(h) for h in header) + " |", "| " + " | ".join(sep) + " |"]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return out


def written_by(command: str) -> str:
    """The line that states which command wrote a file."""
    return f"Written by `{command}`; do not edit by hand."


def write(path: str | Path, lines: list[str]) -> Path:
    """Write the lines (atomically), ending with a newline."""
    path = Path(path)
    atomic_write_text(path, "\n".join(lines).rstrip("\n") + "\n")
    return path


def write_study(result, out: str | Path, stem: str, plots_dir: str, plot, page) -> list[Path]:
    """``<stem>.json``, ``<stem>.md`` and the figures of ``plot(res, folder, command)``.

    ``page(res)`` returns the markdown text; ``res`` is the result as a dict, with the
    written figures listed in ``res["plots"]`` (relative to ``out``).

    Parameters
    ----------
    result : Result
        The study result; its ``meta["command"]`` names the command, ``meta["plots"]``
        (default True) whether figures are drawn.
    out : str or Path
        The folder to write into.
    stem : str
        The name of the JSON and markdown files, without suffix.
    plots_dir : str
        The folder of the figures, relative to ``out``.
    plot : callable
        ``plot(res, folder, command)`` draws the figures and returns their paths.
    page : callable
        ``page(res)`` returns the markdown text.
    """
    out = Path(out)
    res = result.to_dict()
    figs = plot(res, out / plots_dir, result.meta["command"]) if result.meta.get("plots", True) else []
    res["plots"] = result.data["plots"] = [str(p.relative_to(out)) for p in figs]
    return [result.save(out / f"{stem}.json"), write(out / f"{stem}.md", [page(res)])] + figs
