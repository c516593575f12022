"""A sweep of 64 three-lap races (hill circuit, 4 cars, seeds 1-64) on a local Ray with all
CPUs, against the same races run serially in this process; checks the rows are equal.

    python examples/python/bench_sweep.py [--races 64] [--address ADDRESS]

Ray's start-up (a few seconds) is not counted: the local Ray is started and warmed up with
one task first, as a cluster would already be running.
"""

import argparse
import os
import time

os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")

import ray

from carsim.distributed import grid, run_serially, sweep


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--races", type=int, default=64)
    parser.add_argument("--address")
    args = parser.parse_args()
    runs = grid(["hill"], {"base": {}}, seeds=range(1, args.races + 1), mode="race", laps=3, opponents=3)
    ray.init(address=args.address, include_dashboard=False, log_to_driver=False)
    ray.get(ray.remote(lambda: 0).remote())
    cpus = int(ray.cluster_resources().get("CPU", 0))
    start = time.perf_counter()
    rows = sweep(runs)
    on_ray = time.perf_counter() - start
    start = time.perf_counter()
    serial = run_serially(runs)
    alone = time.perf_counter() - start
    assert rows == serial, "the Ray sweep differs from the serial runs"
    simulated = sum(r["race_time"] for r in rows)
    print(f"{len(runs)} races, {simulated:.0f} s simulated: Ray ({cpus} CPUs) {on_ray:.2f} s, "
          f"serial {alone:.2f} s, ratio {alone / on_ray:.2f}x; rows equal bit for bit")
    ray.shutdown()


if __name__ == "__main__":
    main()
