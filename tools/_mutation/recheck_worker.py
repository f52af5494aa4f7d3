"""Worker of ``tools/mutation_score.py --recheck-survivors``: the added tests against many
mutants, one forked child per mutant.

Run with the scratch copy's ``mutants/`` folder as working directory (its ngt_fullcar is
the trampolined one). It first runs each test once on the unmutated code, recording its
duration and the mutated functions it calls (mutmut runs the original body of a function
as ``<name>__mutmut_orig``; a profile hook sees those calls); every import the tests make
happens then, once. Then, for each mutant, it forks, makes the mutant the active one
(mutmut's ``set_mutant_under_test``, and ``MUTANT_UNDER_TEST`` for the processes a test
starts) and runs, with ``-x``, the tests that call the mutated function, fastest first, as
mutmut does: a mutant costs its tests, not a Python start with every import. A mutant that
no test calls is not run (its verdict stays). The exit code of each child is written to
the output file as JSON {mutant: code}; a child that runs longer than the time limit is
ended by SIGALRM (a negative code, counted as a timeout).

    python recheck_worker.py IDS.json MUTANTS.json OUT.json TIMEOUT_S

MUTANTS.json is {"full": [mutant, ...], "quick": [mutant, ...]}: the survivors get every
added test that calls their function, the mutants mutmut has not tested yet only the
fast ones (``QUICK_S``).
"""

from __future__ import annotations

import json
import os
import signal
import sys
import threading
import time
from pathlib import Path

ORIG = "__mutmut_orig"
#: the "quick" mutants (not tested by mutmut yet) get only the tests that took less than
#: this on the unmutated code: a kill is cheap to find, and one not found is left to
#: mutmut's run with every covering test
QUICK_S = 1.0


def _module_of(filename: str, root: Path) -> str | None:
    try:
        rel = Path(filename).resolve().relative_to(root)
    except ValueError:
        return None
    parts = list(rel.with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def main(argv: list[str]) -> int:
    ids = json.loads(open(argv[0]).read())
    todo = json.loads(open(argv[1]).read())      # {"full": [...], "quick": [...]}
    out, limit = argv[2], int(float(argv[3]))
    os.environ["MUTANT_UNDER_TEST"] = ""
    root = Path.cwd().resolve()
    sys.path.insert(0, str(root))
    import pytest
    args = ["-x", "-q", "--tb=no", "-p", "no:cacheprovider", "-p", "no:randomly"]
    null = os.open(os.devnull, os.O_WRONLY)
    saved = os.dup(1), os.dup(2)
    calls: dict[str, set] = {}
    took: dict[str, float] = {}
    os.dup2(null, 1)
    os.dup2(null, 2)
    try:
        for i in ids:
            seen: set = set()

            def hook(frame, event, arg, seen=seen):
                if event == "call" and frame.f_code.co_name.endswith(ORIG):
                    mod = _module_of(frame.f_code.co_filename, root)
                    if mod is not None:
                        seen.add(f"{mod}.{frame.f_code.co_name[:-len(ORIG)]}")
            t0 = time.perf_counter()
            sys.setprofile(hook)
            threading.setprofile(hook)
            try:
                pytest.main([*args, i])
            finally:
                sys.setprofile(None)
                threading.setprofile(None)
            took[i], calls[i] = time.perf_counter() - t0, seen
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
    order = sorted(ids, key=lambda i: took[i])
    codes = {}
    quick = set(todo.get("quick", ()))
    for k in [*todo.get("full", ()), *todo.get("quick", ())]:
        mine = [i for i in order if k.rsplit("__mutmut_", 1)[0] in calls[i]
                and (k not in quick or took[i] < QUICK_S)]
        if not mine:
            continue
        pid = os.fork()
        if pid == 0:                      # the child: one mutant, silent
            os.environ["MUTANT_UNDER_TEST"] = k
            try:        # mutmut >= 3.4 reads the variable once, at import: set it there
                from mutmut.mutation.trampoline import set_mutant_under_test
                set_mutant_under_test(k)
            except ImportError:
                pass
            os.dup2(null, 1)
            os.dup2(null, 2)
            signal.alarm(limit)
            try:
                rc = int(pytest.main([*args, *mine]))
            except BaseException:         # noqa: BLE001 - any escape is a failed run
                rc = 1
            os._exit(rc)
        _, status = os.waitpid(pid, 0)
        codes[k] = os.waitstatus_to_exitcode(status)
    tmp = out + ".tmp"
    with open(tmp, "w") as fh:
        json.dump(codes, fh)
    os.replace(tmp, out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
