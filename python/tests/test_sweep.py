"""Sweeps: the same results as runs one by one, on any number of threads; no memory growth."""

import resource
import sys

import pytest

import panelnav


def scenes(n):
    return [panelnav.Scenario.random(seed) for seed in range(n)]


def test_sweep_gives_the_sequential_results():
    sc = scenes(6)
    one_by_one = [panelnav.simulate(s).summary for s in sc]
    for processes in (1, 2):
        assert panelnav.sweep(sc, processes=processes) == one_by_one
    assert panelnav.sweep(sc, planner="apf") == [panelnav.simulate(s, "apf").summary for s in sc]


def test_sweep_with_a_progress_line(capsys):
    sc = scenes(3)
    assert panelnav.sweep(sc, progress=True) == panelnav.sweep(sc)


def test_a_failing_run_names_its_index():
    with pytest.raises(ValueError, match="planner"):
        panelnav.sweep(scenes(2), planner="nope")
    with pytest.raises(ValueError, match="processes"):
        panelnav.sweep(scenes(2), processes=0)


def rss_kib():
    """Resident memory now (KiB), from /proc where there is one, else the peak."""
    try:
        with open("/proc/self/statm") as f:
            pages = int(f.read().split()[1])
        return pages * resource.getpagesize() // 1024
    except OSError:
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


@pytest.mark.skipif(sys.platform == "win32", reason="resident memory read from /proc or getrusage")
def test_no_memory_growth_over_1000_simulations():
    # A short scene: one robot, no obstacle, the target 0.18 m away (about 100 steps).
    d = panelnav.Scenario.preset("paper-fig4").to_dict()
    d["obstacles"] = []
    d["robots"] = d["robots"][:1]
    d["formation"] = {"distances": []}
    x, y = d["robots"][0][:2]
    d["target"] = [x + 0.1, y + 0.15]
    scenario = panelnav.Scenario.from_dict(d)
    for _ in range(100):
        panelnav.simulate(scenario)
    before = rss_kib()
    for _ in range(1000):
        r = panelnav.simulate(scenario)
    after = rss_kib()
    assert r.status == "reached"
    # A leak of one trajectory per run (tens of kB) would be tens of MB here.
    assert after - before < 4096, f"resident memory grew by {after - before} KiB"
