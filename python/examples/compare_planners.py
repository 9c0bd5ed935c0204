"""The flow planner against the classic potential field (APF) over a seed sweep.

    python python/examples/compare_planners.py [--count 40] [--kind hard] [--plot out.png]

Runs the same random scenes with both planners on every core (panelnav.sweep), prints a
table of arrivals, stalls, contacts and path lengths, and with matplotlib installed plots each
planner's time to the target per scene.
"""

import argparse
import statistics
import time

import panelnav


def table(name, summaries, robots):
    n = len(summaries)
    reached = [s for s in summaries if s["leader_reached"]]
    stalled = sum(s["stalled"] for s in summaries)
    contacts = sum(s["collisions"] + s["robot_collisions"] for s in summaries)
    whole = sum(s["reached"] and s["robots_reached"] == r for s, r in zip(summaries, robots))
    t = statistics.median(s["time_s"] for s in reached) if reached else float("nan")
    print(f"{name:5} | leader {len(reached):3}/{n} | whole formation {whole:3}/{n} | {stalled:3} stalled"
          f" | {contacts:3} contacts | median time {t:6.1f} s")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=40, help="scenes (seeds 0..count-1)")
    ap.add_argument("--kind", default="hard", choices=["plain", "hard", "dynamic"])
    ap.add_argument("--plot", help="write the plot here (needs matplotlib)")
    args = ap.parse_args()
    scenes = [panelnav.Scenario.random(seed, args.kind) for seed in range(args.count)]
    results = {}
    for planner in ("flow", "apf"):
        t0 = time.perf_counter()
        results[planner] = panelnav.sweep(scenes, planner=planner, progress=True)
        print(f"{planner}: {args.count} runs in {time.perf_counter() - t0:.1f} s")
    print()
    for planner, summaries in results.items():
        table(planner, summaries, [s.robots for s in scenes])
    if args.plot:
        try:
            import matplotlib

            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
        except ImportError:
            print("matplotlib is not installed: no plot")
            return
        fig, ax = plt.subplots(figsize=(7, 4))
        for planner, marker in (("flow", "o"), ("apf", "x")):
            xs = range(args.count)
            ys = [s["time_s"] if s["leader_reached"] else float("nan") for s in results[planner]]
            ax.scatter(xs, ys, marker=marker, label=planner)
        ax.set_xlabel("scene (seed)")
        ax.set_ylabel("time to the target (s); gaps: not reached")
        ax.legend()
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
