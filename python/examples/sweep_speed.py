"""Simulations per second: panelnav.sweep against the command line run once per scene.

    python python/examples/sweep_speed.py [--count 100] [--cli target/release/panelnav] [--json]

The same scenes (random "plain" scenes, seeds 0..count-1) three ways on this machine:
`panelnav sim FILE --json` in a loop (as a script does it today), sweep on one thread and
sweep on every core. Prints a table (and JSON with --json) with the ratios.
"""

import argparse
import json
import os
import subprocess
import tempfile
import time
from pathlib import Path

import panelnav


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=100)
    ap.add_argument("--kind", default="plain", choices=["plain", "hard", "dynamic"])
    ap.add_argument("--cli", default=str(Path(__file__).resolve().parents[2] / "target" / "release" / "panelnav"))
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    scenes = [panelnav.Scenario.random(seed, args.kind) for seed in range(args.count)]
    with tempfile.TemporaryDirectory() as tmp:
        paths = []
        for k, s in enumerate(scenes):
            p = Path(tmp) / f"scene-{k}.json"
            p.write_text(s.to_json())
            paths.append(p)
        t0 = time.perf_counter()
        cli = [json.loads(subprocess.run([args.cli, "sim", str(p), "--json"], check=True, capture_output=True, text=True).stdout) for p in paths]
        cli_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    one = panelnav.sweep(scenes, processes=1)
    one_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    every = panelnav.sweep(scenes)
    every_s = time.perf_counter() - t0
    same = all(a == b for a, b in zip(cli, every)) and one == every
    cores = os.cpu_count()
    rows = [("CLI loop", cli_s, 1), ("sweep, 1 thread", one_s, 1), (f"sweep, {cores} threads", every_s, cores)]
    print(f"{args.count} {args.kind} scenes, same summaries: {same}")
    print(f"{'way':22} {'wall s':>8} {'runs/s':>8} {'vs CLI':>7}")
    for name, secs, _ in rows:
        print(f"{name:22} {secs:8.2f} {args.count / secs:8.1f} {cli_s / secs:6.2f}x")
    print(f"GIL-free speed-up from 1 to {cores} threads: {one_s / every_s:.2f}x")
    if args.json:
        print(json.dumps({"count": args.count, "kind": args.kind, "cores": cores, "same_summaries": same,
                          "cli_loop_s": cli_s, "sweep_1_s": one_s, "sweep_all_s": every_s,
                          "speedup_vs_cli": cli_s / every_s, "speedup_1_to_all": one_s / every_s}))


if __name__ == "__main__":
    main()
