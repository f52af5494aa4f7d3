"""Many runs (:mod:`ngt_fullcar.runner`): cache, resume, parallel and Dask give the same numbers."""

import pytest

from helpers import run_case
from ngt_fullcar.parameters import ModelParams
from ngt_fullcar.runner import Cache, Runner
from ngt_fullcar.spec import RunSpec


def _specs(n):
    p = ModelParams.from_dict({"run": {"duration": 6.0}})
    return [RunSpec.for_case("case1", "native", p).with_seed(s) for s in range(1, n + 1)]


def test_cache_resume_and_parallel_equal_serial(tmp_path):
    specs = _specs(3)
    root = tmp_path / "cache"
    one = Runner(root, jobs=1, progress=False).run(specs[:1])       # "interrupted" after one
    first = (root / specs[0].key() / "summary.json").stat().st_mtime_ns
    res = Runner(root, jobs=2, progress=False).run(specs)           # resumes in parallel
    assert (root / specs[0].key() / "summary.json").stat().st_mtime_ns == first
    assert res[0].summary == one[0].summary
    assert {p.name for p in root.iterdir()} >= {s.key() for s in specs}
    # what the pool computed equals a direct run in this process
    direct = run_case("case1", "native", specs[2].params, keep_series=False).summary
    assert res[2].summary["rms_acc_z_m_s2"] == direct["rms_acc_z_m_s2"]
    # a changed parameter is a new run
    changed = specs[0].with_params({"vehicle": {"c_secondary": 14000.0}})
    assert changed.key() != specs[0].key()
    assert Cache(root).load(changed.key(), False) is None


@pytest.mark.slow
def test_dask_local_cluster(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    specs = _specs(2)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        res = Runner(tmp_path / "c", scheduler=client, progress=False).run(specs)
    ref = run_case("case1", "native", specs[1].params, keep_series=False).summary
    assert res[1].summary["rms_acc_z_m_s2"] == ref["rms_acc_z_m_s2"]


@pytest.mark.slow
def test_map_keeps_the_order_and_retries_a_dead_worker_once(tmp_path):
    """``Runner.map`` (the quarter cars' path): results in the items' order from two
    workers; an item whose worker is killed (SIGKILL) runs again in a fresh pool and
    gives its result; an item that kills its worker every time is RunFailed, one line."""
    import math
    from helpers import die_always, die_once
    from ngt_fullcar.errors import RunFailed
    r = Runner(jobs=2, progress=False)
    assert r.map(math.sqrt, [1.0, 4.0, 9.0, 16.0, 25.0]) == [1.0, 2.0, 3.0, 4.0, 5.0]
    (tmp_path / "m2b").write_text("")        # the second item does not die
    assert r.map(die_once, [str(tmp_path / "m2"), str(tmp_path / "m2b")]) == [42, 42]
    assert (tmp_path / "m2").read_text() == "died"
    with pytest.raises(RunFailed, match="failed twice"):
        r.map(die_always, [0, 1])
    assert Runner(jobs=1, progress=False).map(math.sqrt, [4.0]) == [2.0]
