"""The layering of the package: no import circle, no hidden imports, the bottom modules alone.

Counting the imports inside functions too: a function-level import of one of our own
modules is allowed only where the allow-list below says why.
"""

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "ngt_fullcar"

#: module -> reason for importing our own modules inside functions
LAZY_ALLOWED: dict[str, str] = {}
#: modules that import nothing of the package (python-control's exception.py / config.py)
BOTTOM = ("ngt_fullcar.errors", "ngt_fullcar.constants", "ngt_fullcar.reference")
#: layers from the bottom up; a module may import only its own layer or lower ones
LAYERS = [
    ("errors", "constants", "reference"),
    ("paramtools", "io", "stats"),
    ("fda",),
    ("parameters",),
    ("carbody", "wheelrail", "profiles", "creep"),
    ("vehicle",),
    ("track", "comfort", "linear", "design", "fmu_build", "fmu_archive", "stability"),
    ("spec",),
    ("model",),
    ("simulate",),
    ("runner", "sweep"),
    ("studies",),
    ("render",),
    ("results", "bench", "api"),
    ("commands",),
    ("cli", "__main__"),
]


def _modules():
    out = {}
    for p in PKG.rglob("*.py"):
        rel = p.relative_to(PKG.parent).with_suffix("")
        name = ".".join(rel.parts)
        out[name[:-9] if name.endswith(".__init__") else name] = p
    return out


def _imports(mods):
    """(module, imported module, line, inside a function?) of every import of our own modules."""
    found = []
    for m, p in mods.items():
        tree = ast.parse(p.read_text())
        pkg = m if p.name == "__init__.py" else m.rsplit(".", 1)[0]
        funcs = {id(n) for f in ast.walk(tree) if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef))
                 for n in ast.walk(f)}
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = pkg.split(".")[:len(pkg.split(".")) - node.level + 1]
                    tgt = ".".join(base + ([node.module] if node.module else []))
                else:
                    tgt = node.module or ""
                targets = [f"{tgt}.{a.name}" if f"{tgt}.{a.name}" in mods else tgt for a in node.names]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                continue
            for t in targets:
                if t in mods and t != m:
                    found.append((m, t, node.lineno, id(node) in funcs))
    return found


MODS = _modules()
IMPORTS = _imports(MODS)


def _layer(mod: str) -> int:
    part = mod.split(".")[1] if "." in mod else ""
    for i, names in enumerate(LAYERS):
        if part in names:
            return i
    raise AssertionError(f"{mod} is in no layer of test_architecture.LAYERS")


def test_no_import_circle():
    graph = {m: set() for m in MODS}
    for a, b, _, _ in IMPORTS:
        graph[a].add(b)
    seen, stack, cycle = set(), [], []

    def visit(v):
        if v in stack:
            cycle.append(stack[stack.index(v):] + [v])
            return
        if v in seen:
            return
        seen.add(v)
        stack.append(v)
        for w in sorted(graph[v]):
            visit(w)
        stack.pop()
    for m in sorted(graph):
        visit(m)
    assert not cycle, f"import circle: {' -> '.join(cycle[0])}"


def test_no_hidden_imports_of_our_modules():
    lazy = [(a, b, n) for a, b, n, inside in IMPORTS if inside and a not in LAZY_ALLOWED]
    assert not lazy, f"function-level imports of our own modules: {lazy}"


@pytest.mark.parametrize("mod", BOTTOM)
def test_bottom_modules_import_nothing_of_the_package(mod):
    assert [b for a, b, _, _ in IMPORTS if a == mod] == []


def test_every_import_goes_down_the_layers():
    up = [(a, b, n) for a, b, n, _ in IMPORTS
          if a != "ngt_fullcar" and b != "ngt_fullcar" and _layer(b) > _layer(a)]
    assert not up, f"imports upward: {up}"


def _code_constants(tree):
    """Numeric constants and non-docstring string constants of a module."""
    docs = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.FunctionDef, ast.ClassDef, ast.AsyncFunctionDef)):
            body = getattr(node, "body", [])
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                docs.add(id(body[0].value))
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and id(node) not in docs:
            yield node.value


#: values of the study's Table 5.2 and quarter-car results: typed only in reference.py
STUDY_VALUES = (0.1778, 1.72, 6.86, 6.03, 2.74, 2.86, 4.22, 0.0395, 0.0291, 109099.0, 153145.0)


def test_study_numbers_are_typed_once():
    """The study's published numbers live in reference.py; code elsewhere refers to them."""
    import re
    pattern = re.compile(r"(?<![\d.])(" + "|".join(re.escape(f"{v:g}") for v in STUDY_VALUES)
                         + r")(?![\d])")
    offenders = []
    for m, p in MODS.items():
        if m == "ngt_fullcar.reference":
            continue
        for c in _code_constants(ast.parse(p.read_text())):
            if isinstance(c, float) and c in STUDY_VALUES:
                offenders.append((m, c))
            elif isinstance(c, str) and pattern.search(c):
                offenders.append((m, pattern.search(c).group(1)))
    assert not offenders, f"study numbers outside reference.py: {offenders}"


def test_the_architecture_page_lists_the_layers_of_this_test():
    """docs/architecture.md names the layers, from the top, as LAYERS holds them."""
    import re
    text = (PKG.parent / "docs" / "architecture.md").read_text()
    m = re.search(r"These are the (\w+) layers of `tests/test_architecture.py`, from the top:\n"
                  r"(.+?),\s+and the bottom\.", text, re.S)
    assert m is not None
    words = ["", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten",
             "eleven", "twelve", "thirteen", "fourteen", "fifteen", "sixteen", "seventeen",
             "eighteen"]
    assert m.group(1) == words[len(LAYERS)]
    listed = [tuple(x.strip("`") for x in grp.strip().split("/"))
              for grp in m.group(2).replace("\n", " ").split(", ")]
    assert listed == [tuple(layer) for layer in reversed(LAYERS[1:])]


def test_scenario_scripts_are_thin_entry_points():
    # scenarios/ holds the scripts that write results/: each calls the package's command
    # line from behind a main guard (spawned workers import it) in a few lines; the
    # developer tools (the mutation run) live in tools/
    root = PKG.parent
    scripts = sorted((root / "scenarios").glob("*.py"))
    assert len(scripts) >= 10
    for p in scripts:
        text = p.read_text()
        assert len(text.splitlines()) <= 30, f"{p.name}: {len(text.splitlines())} lines"
        tree = ast.parse(text)
        guards = [n for n in tree.body if isinstance(n, ast.If)
                  and "__name__" in ast.unparse(n.test) and "__main__" in ast.unparse(n.test)]
        assert len(guards) == 1, f"{p.name}: no main guard"
    assert not (root / "scenarios" / "mutation_score.py").exists()
    assert (root / "tools" / "mutation_score.py").exists()
