#!/usr/bin/env python3
"""Writes N transfer tasks over the letter W as JSON lines, for `mkt batch` (a research sweep).

    python3 bench/make_sweep.py --mkt target/release/mkt --n 10000 --out /tmp/sweep.jsonl
    target/release/mkt batch --demos data/letters/W.json --k 8 --tasks /tmp/sweep.jsonl --out /tmp/results.jsonl

The source via-points are the start, the middle and the end of the W reproduction (K = 8,
200 samples, from `mkt fit` + `mkt reproduce`); each task moves every target by a seeded
random offset of up to 15 % of the letter's size per axis (numpy default_rng(seed)).
"""
import argparse, json, os, subprocess, tempfile

import numpy as np

ap = argparse.ArgumentParser()
root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ap.add_argument("--mkt", default=os.path.join(root, "target", "release", "mkt"))
ap.add_argument("--n", type=int, default=10000)
ap.add_argument("--k", type=int, default=8)
ap.add_argument("--seed", type=int, default=0)
ap.add_argument("--out", required=True)
a = ap.parse_args()
with tempfile.TemporaryDirectory() as tmp:
    model = os.path.join(tmp, "model.json")
    subprocess.run([a.mkt, "fit", "--demos", os.path.join(root, "data/letters/W.json"), "--k", str(a.k), "--out", model],
                   check=True, capture_output=True)
    traj = json.loads(subprocess.run([a.mkt, "reproduce", "--model", model, "--samples", "201"], check=True,
                                     capture_output=True, text=True).stdout)
x = np.asarray(traj["x"])
via = x[[0, 100, 200]]
size = x.max(axis=0) - x.min(axis=0)
rng = np.random.default_rng(a.seed)
with open(a.out, "w") as f:
    for _ in range(a.n):
        target = via + rng.uniform(-0.15, 0.15, via.shape) * size
        f.write(json.dumps({"k": a.k, "samples": 200, "source_via": via.tolist(), "target_via": target.tolist()}) + "\n")
