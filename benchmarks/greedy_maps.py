#!/usr/bin/env python
"""The greedy policy of every network snapshot of a run, read off the network without simulating.

    python benchmarks/greedy_maps.py results/paper

The tube's sensors say which section contracts now (a one-hot vector, or zeros at the start), so with
single-section actions the greedy policy is a map from 11 inputs to 10 actions. For every snapshot in
``RUN/snapshots/`` (and the final ``checkpoint.pt``) this prints the map, the greedy rollout it gives
from the start state (the sequence an episode without exploration would contract) and whether the map
is the travelling wave (section i -> i + 1 for every i). Whether the learned policy was lost and found
again between snapshots (the paper's "catastrophic forgetting") shows directly, without an episode
per snapshot. Writes ``RUN/greedy_maps.json``.
"""
from __future__ import annotations

import argparse
import json
import os

def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run")
    ap.add_argument("--steps", type=int, default=20, help="length of the printed greedy rollout (actions)")
    a = ap.parse_args(argv)
    from pnd.learn.checkpoint import load_checkpoint
    from pnd.learn.trainer import CHECKPOINT, list_snapshots, load_snapshot
    from pnd.scenes.peristalsis.greedy_map import greedy_map, rollout

    snaps = {e: load_snapshot(p) for e, p in list_snapshots(a.run).items()}
    final = load_checkpoint(os.path.join(a.run, CHECKPOINT))
    snaps["final"] = final["agent"]["q_net"] if "agent" in final else final["q_net"]
    rows = []
    print("| episodes trained | greedy map (section: next) | greedy rollout | travelling wave |")
    print("|---|---|---|---|")
    for e, st in snaps.items():
        n = st[[k for k in st if k.endswith("weight")][-1]].shape[0]
        m = greedy_map(st, n)
        wave = all(m[str(i)] == (i + 1) % n for i in range(n))
        seq = rollout(m, a.steps)
        rows.append({"episodes": e, "map": m, "rollout": seq, "wave": wave})
        print(f"| {e} | start:{m['start']} " + " ".join(f"{i}:{m[str(i)]}" for i in range(n))
              + f" | {'-'.join(map(str, seq))} | {'yes' if wave else 'no'} |")
    with open(os.path.join(a.run, "greedy_maps.json"), "w") as f:
        json.dump(rows, f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
