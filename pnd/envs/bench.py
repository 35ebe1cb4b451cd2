"""Scaling of the peristalsis env over worker processes: ``python -m pnd.envs.bench --preset tiny``.

Prints one JSON line per process count (0 = one in-process env, no workers): episodes per hour,
seconds per action, start-up seconds (not counted in the rate).  See :func:`pnd.envs.vector.benchmark`.
"""
from pnd.envs.vector import benchmark


def _main(argv=None):
    import argparse
    import json

    ap = argparse.ArgumentParser(prog="python -m pnd.envs.bench",
                                 description="Episodes per hour of the peristalsis env with 0 (in-process), 1, 2... workers")
    ap.add_argument("--preset", default="tiny")
    ap.add_argument("--processes", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--episodes", type=int, default=2, help="episodes per process")
    ap.add_argument("--actions", type=int, default=None, help="override the episode length")
    a = ap.parse_args(argv)
    ov = {} if a.actions is None else {"actions": a.actions}
    for n in a.processes:
        print(json.dumps(benchmark(n, a.preset, a.episodes, **ov)), flush=True)


if __name__ == "__main__":
    _main()
