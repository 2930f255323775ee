#!/usr/bin/env python3
"""Draws docs/gmm-w.png, the README picture: letter W's demonstrations, the GMM that
`mkt fit` learns from them (1σ and 2σ ellipses of each component's spatial covariance), and the
GMR reproduction of `mkt reproduce` (mean, with a tube of its 1σ and 2σ covariance ellipses).

Run from the repository root (needs matplotlib):  python3 scripts/plot_readme.py
Set MKT to a built `mkt` binary to skip `cargo run`.
"""
import json
import os
import pathlib
import subprocess
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Ellipse  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
DEMOS = ROOT / "data/letters/W.json"
OUT = ROOT / "docs/gmm-w.png"


def mkt(*args):
    cmd = [os.environ["MKT"]] if os.environ.get("MKT") else ["cargo", "run", "--quiet", "--bin", "mkt", "--"]
    subprocess.run(cmd + list(args), cwd=ROOT, check=True)


def ellipse(mean, cov, n_sigma, **style):
    vals, vecs = np.linalg.eigh(np.asarray(cov))
    angle = np.degrees(np.arctan2(vecs[1, 1], vecs[0, 1]))
    w, h = 2 * n_sigma * np.sqrt(vals[1]), 2 * n_sigma * np.sqrt(vals[0])
    return Ellipse(mean, w, h, angle=angle, **style)


def main():
    with tempfile.TemporaryDirectory() as tmp:
        model_path, traj_path = pathlib.Path(tmp, "model.json"), pathlib.Path(tmp, "traj.json")
        mkt("fit", "--demos", str(DEMOS), "--out", str(model_path))
        mkt("reproduce", "--model", str(model_path), "--samples", "200", "--out", str(traj_path))
        model = json.loads(model_path.read_text())
        traj = json.loads(traj_path.read_text())
    demos = json.loads(DEMOS.read_text())["demos"]
    gmm = model["gmm"]
    k = len(gmm["priors"])

    fig, ax = plt.subplots(figsize=(7.5, 6), dpi=110)
    # The tube: opaque light ellipses of Σ̂(t), so overlaps do not darken (2σ under 1σ).
    x, cov = np.asarray(traj["x"]), np.asarray(traj["covariance"])
    for n_sigma, shade in ((2, "#dce9f5"), (1, "#b3d1ec")):
        for i in range(len(x)):
            ax.add_patch(ellipse(x[i], cov[i], n_sigma, color=shade, lw=0, zorder=1))
    for i, d in enumerate(demos):
        xd = np.asarray(d["x"])
        ax.plot(xd[:, 0], xd[:, 1], color="0.45", lw=0.7, alpha=0.7, zorder=2, label="demonstrations" if i == 0 else None)
    colors = plt.cm.viridis(np.linspace(0.05, 0.9, k))
    for j in range(k):
        mu = np.asarray(gmm["means"][j])[1:]
        sigma = np.asarray(gmm["covariances"][j])[1:, 1:]
        for n_sigma, ls in ((1, "-"), (2, "--")):
            ax.add_patch(ellipse(mu, sigma, n_sigma, fill=False, ec=colors[j], lw=1.6, ls=ls, zorder=4))
        ax.plot(*mu, "o", color=colors[j], ms=4, zorder=5)
        ax.annotate(f"k={j + 1}", mu, textcoords="offset points", xytext=(5, 5), fontsize=8, color=colors[j], zorder=5)
    ax.plot(x[:, 0], x[:, 1], color="tab:blue", lw=2.2, zorder=3, label="GMR mean, tube of 1σ and 2σ")
    ax.plot([], [], color=colors[k // 2], lw=1.6, label=f"GMM, K = {k} by auto (1σ solid, 2σ dashed)")
    ax.set_aspect("equal")
    ax.set_title(f"Letter W: {len(demos)} demonstrations, GMM over (t, x, y) and its GMR")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2, fontsize=8, frameon=False)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    fig.tight_layout()
    OUT.parent.mkdir(exist_ok=True)
    fig.savefig(OUT)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
