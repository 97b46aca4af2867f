#!/usr/bin/env python3
"""Peduncle Studio beside the paper's own stack: the same features, exported by
`peduncle features`, fed to scikit-learn's SVC with the same kernel, gamma and C; prints
scikit-learn's fit and decision_function times next to `peduncle train` and `peduncle predict`
on the same clouds, in the same run.

    python3 tests/bench/sklearn_compare.py build/app/cli/peduncle --test TEST.ply TRAIN.ply...

Uses Debian's python3-sklearn (/usr/bin/python3). Training data: labelled clouds (for example
from `peduncle generate`).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

try:
    from sklearn.svm import SVC
except ImportError:
    sys.exit("scikit-learn is not installed (apt-get install python3-sklearn)")


def features(peduncle, cloud, out):
    subprocess.run([peduncle, "features", "--in", cloud, "--out", out], check=True,
                   stderr=subprocess.DEVNULL)
    data = np.loadtxt(out, delimiter=",", skiprows=1, ndmin=2)
    labels = data[:, 3].astype(int)
    keep = np.isin(labels, [1, 2, 3])
    return data[keep, 4:], (labels[keep] == 2).astype(int)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("peduncle")
    ap.add_argument("train", nargs="+")
    ap.add_argument("--test", required=True)
    ap.add_argument("--gamma", type=float, default=0.01)
    ap.add_argument("--C", type=float, default=100.0)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        xs, ys = zip(*(features(args.peduncle, c, os.path.join(tmp, f"{i}.csv"))
                       for i, c in enumerate(args.train)))
        x, y = np.vstack(xs), np.concatenate(ys)
        xt, yt = features(args.peduncle, args.test, os.path.join(tmp, "test.csv"))

        t = time.perf_counter()
        svc = SVC(kernel="rbf", gamma=args.gamma, C=args.C).fit(x, y)
        sk_fit = time.perf_counter() - t
        t = time.perf_counter()
        svc.decision_function(xt)
        sk_predict = time.perf_counter() - t

        model = os.path.join(tmp, "m.model")
        out = subprocess.run([args.peduncle, "train", "--json", "--out", model,
                              "--gamma", str(args.gamma), "--C", str(args.C), *args.train],
                             check=True, capture_output=True, text=True).stdout
        ours_train = json.loads(out)
        out = subprocess.run([args.peduncle, "predict", "--json", "--model", model, "--in",
                              args.test, "--out", os.path.join(tmp, "s.ply")],
                             check=True, capture_output=True, text=True).stdout
        ours_predict = json.loads(out)

    print(f"training points {len(y)} ({int(y.sum())} peduncle), test points {len(yt)}")
    print(f"{'':24}{'scikit-learn SVC':>18}{'peduncle':>12}{'ratio':>8}")
    print(f"{'fit seconds':24}{sk_fit:18.3f}{ours_train['seconds']:12.3f}"
          f"{sk_fit / max(ours_train['seconds'], 1e-9):8.1f}")
    print(f"{'support vectors':24}{int(svc.n_support_.sum()):18d}{ours_train['support_vectors']:12d}")
    print(f"{'decision seconds':24}{sk_predict:18.4f}{ours_predict['seconds_scoring']:12.4f}"
          f"{sk_predict / max(ours_predict['seconds_scoring'], 1e-9):8.1f}")


if __name__ == "__main__":
    main()
