"""The public functions' docstrings follow numpydoc: every public function or method with
three parameters or more has a ``Parameters`` section that names each of them.

    python tests/test_docstrings.py [FILE ...]     lists what is missing (all files: none given)
"""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "ngt_fullcar"


def _documented(doc: str) -> set[str] | None:
    """The names the Parameters section of ``doc`` lists (None: it has none)."""
    m = re.search(r"^Parameters\n-{10,}\n(.*?)(?=^\S[^\n]*\n-{3,}\n|\Z)", doc, re.S | re.M)
    if m is None:
        return None
    names = set()
    for line in m.group(1).splitlines():
        if line and not line[0].isspace():
            head = line.split(" : ", 1)[0]
            names.update(n.strip().lstrip("*") for n in head.split(","))
    return names


def missing(files=None) -> list[str]:
    """``file:line: function: what is missing`` for every public function of three
    parameters or more without a complete Parameters section."""
    out = []
    for p in sorted(files or PKG.rglob("*.py")):
        p = Path(p).resolve()
        tree = ast.parse(p.read_text())

        def visit(node, cls=None):
            for n in ast.iter_child_nodes(node):
                if isinstance(n, ast.ClassDef) and not n.name.startswith("_"):
                    visit(n, n.name)
                elif isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)) \
                        and not n.name.startswith("_"):
                    a = n.args
                    args = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs]
                    if cls is not None and args and args[0] in ("self", "cls"):
                        args = args[1:]
                    args += [x.arg for x in (a.vararg, a.kwarg) if x is not None]
                    if len(args) < 3:
                        continue
                    names = _documented(ast.get_docstring(n) or "")
                    where = f"{p.relative_to(PKG.parent)}:{n.lineno}: {(cls + '.') if cls else ''}{n.name}"
                    if names is None:
                        out.append(f"{where}: no Parameters section")
                    elif set(args) - names:
                        out.append(f"{where}: Parameters lacks {', '.join(sorted(set(args) - names))}")
        visit(tree)
    return out


def test_every_public_function_of_three_parameters_documents_them():
    gaps = missing()
    assert len(gaps) == 0, "\n".join(gaps)


def test_the_check_reads_numpydoc_sections():
    doc = "One line.\n\nParameters\n----------\na, b : float\n    Two.\n*args : int\n    More.\n\n" \
          "Returns\n-------\nfloat\n"
    assert _documented(doc) == {"a", "b", "args"}
    assert _documented("One line.\n\nReturns\n-------\nfloat\n") is None


if __name__ == "__main__":
    gaps = missing([Path(f) for f in sys.argv[1:]] or None)
    print("\n".join(gaps) if gaps else "no gaps")
    print(f"{len(gaps)} gap(s)")
