#!/usr/bin/env python3
"""mkt bench side by side with scikit-learn and gmr, in one run, on exactly the same data.

    pip install scikit-learn gmr numpy
    cargo build --release && python3 bench/peer_bench.py            # K = 8, 7 demos of W x 1000

1. Runs `mkt bench --json --dump-samples FILE` (our medians; FILE gets the aligned samples EM
   ran on, the time-bin initial mixture, the fitted mixture, the scalar regulariser and the
   tolerance).
2. scikit-learn `GaussianMixture(covariance_type="full")` on those samples, started from the
   same initial mixture (weights, means and precisions of the time bins), with the same
   regulariser (`reg_covar`) and the same stopping rule: ours stops when
   |dL| <= tol |L| for the total log-likelihood L; sklearn when the change of the mean
   log-likelihood L/N is below its `tol`, so its tol = tol |L/N| (L from our fit).
   Per iteration = fit time / n_iter_ (both sides include their initialisation and final
   scoring, as a user's fit does).
3. gmr `GMM(priors, means, covariances).predict([0], t)` with our fitted mixture at the same
   number of times (gmr returns the means only; our figure includes covariances and beta too).
4. `--clock cpu` measures CPU time of each process (all threads: time.process_time here,
   CLOCK_PROCESS_CPUTIME_ID in mkt) instead of elapsed time, for a loaded machine.
5. Prints both medians and the ratios (peer / mkt: > 1 means mkt is faster).
"""

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np


CLOCK = time.perf_counter


def median_ms(fn, repeats, min_batch_s=1e-3):
    t0 = CLOCK()
    fn()
    once = CLOCK() - t0
    inner = max(1, int(np.ceil(min_batch_s / max(once, 1e-9))))
    out = []
    for _ in range(repeats):
        t0 = CLOCK()
        for _ in range(inner):
            fn()
        out.append((CLOCK() - t0) * 1e3 / inner)
    return statistics.median(out)


def machine():
    model = platform.processor() or "?"
    try:
        for line in subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines():
            if line.startswith("Model name:"):
                model = line.split(":", 1)[1].strip()
    except OSError:
        pass
    load = os.getloadavg()
    return f"{model}, {os.cpu_count()} logical cores, load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap.add_argument("--mkt", default=os.path.join(root, "target", "release", "mkt"), help="the mkt binary (release build)")
    ap.add_argument("--k", type=int, default=8)
    ap.add_argument("--samples", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=11)
    ap.add_argument("--demos", nargs="*", default=[])
    ap.add_argument("--clock", choices=["wall", "cpu"], default="wall",
                    help="elapsed time, or CPU time of the process (all threads) on both sides")
    ap.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    args = ap.parse_args()
    global CLOCK
    CLOCK = time.perf_counter if args.clock == "wall" else time.process_time

    import sklearn
    import gmr
    from sklearn.mixture import GaussianMixture

    if not os.path.exists(args.mkt):
        sys.exit(f"peer_bench: {args.mkt} not found; run `cargo build --release` first or pass --mkt")
    with tempfile.TemporaryDirectory() as tmp:
        dump_path = os.path.join(tmp, "samples.json")
        cmd = [args.mkt, "bench", "--json", "--k", str(args.k), "--samples", str(args.samples),
               "--repeats", str(args.repeats), "--clock", args.clock, "--dump-samples", dump_path]
        if args.demos:
            cmd += ["--demos", *args.demos]
        ours = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
        with open(dump_path) as f:
            dump = json.load(f)

    x = np.asarray(dump["samples"], dtype=float)
    k = dump["k"]
    init = dump["init"]
    covs = np.asarray(init["covariances"])
    tol_sk = dump["tolerance"] * abs(dump["log_likelihood"] / len(x))

    def sk_fit():
        g = GaussianMixture(n_components=k, covariance_type="full", reg_covar=dump["reg_covar"], tol=tol_sk,
                            max_iter=dump["max_iterations"], weights_init=np.asarray(init["priors"]),
                            means_init=np.asarray(init["means"]), precisions_init=np.linalg.inv(covs))
        g.fit(x)
        return g

    g = sk_fit()
    sk_ms = median_ms(sk_fit, max(3, args.repeats // 2))
    sk_ll = g.score(x) * len(x)

    fitted = dump["fitted"]
    model = gmr.GMM(n_components=k, priors=np.asarray(fitted["priors"]), means=np.asarray(fitted["means"]),
                    covariances=np.asarray(fitted["covariances"]))
    t = np.linspace(0.0, x[:, 0].max(), dump["gmr_samples"])[:, None]
    gmr_ms = median_ms(lambda: model.predict(np.array([0]), t), args.repeats)

    rows = [
        ("EM to convergence", ours["em_fit_ms"], sk_ms, f"{ours['em_iterations']} vs {g.n_iter_} iterations", ">= 10x"),
        ("EM per iteration", ours["em_ms_per_iteration"], sk_ms / g.n_iter_, "", ">= 10x"),
        (f"GMR of {dump['gmr_samples']} samples", ours["gmr_1000_ms"], gmr_ms, "gmr: means only", ">= 20x"),
    ]
    print(f"machine: {machine()}")
    print(f"clock: {args.clock} (both sides)")
    print(f"data: {len(x)} samples x {x.shape[1]} (t, x, y[, z]), K = {k}, reg_covar = {dump['reg_covar']:.6g}, "
          f"tolerance {dump['tolerance']:g} relative (sklearn tol {tol_sk:.3g})")
    print(f"peers: scikit-learn {sklearn.__version__}, gmr {getattr(gmr, '__version__', '?')}, numpy {np.__version__}, "
          f"Python {platform.python_version()}")
    print(f"log-likelihood: mkt {dump['log_likelihood']:.6f}, sklearn {sk_ll:.6f}")
    if args.markdown:
        print("\n| stage | mkt (ms) | peer (ms) | peer / mkt | target | note |\n| --- | ---: | ---: | ---: | --- | --- |")
        for name, a, b, note, target in rows:
            print(f"| {name} | {a:.4g} | {b:.4g} | {b / a:.1f}x | {target} | {note} |")
    else:
        print(f"\n{'stage':<26}{'mkt ms':>12}{'peer ms':>12}{'ratio':>9}  target   note")
        for name, a, b, note, target in rows:
            print(f"{name:<26}{a:>12.4g}{b:>12.4g}{b / a:>8.1f}x  {target:<8} {note}")
    print("\nother mkt stages (ms): transfer %.4g, interactive update %.4g, IK path %.4g"
          % (ours["transfer_ms"], ours["interactive_update_ms"], ours["ik_path_1000_ms"]))


if __name__ == "__main__":
    main()
