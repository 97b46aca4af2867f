#!/usr/bin/env python3
"""Peduncle Studio from Python, notebook style: load the sample dataset, train the paper's
detector on its training clouds, score the test clouds, plot the precision-recall curve and write
the scored clouds.

    python3 examples/sample_notebook.py [--dataset MANIFEST] [--out DIR]

The dataset defaults to the installed sample (/usr/share/peduncle-studio/sample/manifest.json)
or the source tree's datasets/sample. With the module from a build folder, run it with
PYTHONPATH=build/python. matplotlib (python3-matplotlib) is optional: without it the curve is
written as pr.csv only.
"""

# %% Setup
import argparse
import os
import sys
from pathlib import Path

import numpy as np

import peduncle

here = Path(__file__).resolve().parent
candidates = [Path("/usr/share/peduncle-studio/sample/manifest.json"),
              here.parent / "datasets" / "sample" / "manifest.json"]
parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--dataset", default=next((str(p) for p in candidates if p.exists()), None))
parser.add_argument("--out", default="peduncle-example")
parser.add_argument("--max-samples", type=int, default=5000)
args = parser.parse_args()
if not args.dataset:
    sys.exit("no sample dataset found: pass --dataset MANIFEST")
out = Path(args.out)
out.mkdir(parents=True, exist_ok=True)


def bar(fraction, message):
    """A progress callback: return False to cancel."""
    print(f"\r  {fraction:5.1%} {message[:60]:<60}", end="", file=sys.stderr, flush=True)
    return True


# %% Load the dataset
dataset = peduncle.load_dataset(args.dataset)
by_id = {c["id"]: c for c in dataset["clouds"]}
split = dataset["splits"]["50-50"]
train = [by_id[i] for i in split["train"]]
test = [by_id[i] for i in split["test"]]
print(f"{dataset['name']}: {len(train)} training and {len(test)} test clouds")
first = peduncle.read_cloud(train[0]["path"])
counts = np.bincount(first.labels, minlength=4)
print(f"{train[0]['id']}: {len(first)} points, xyz {first.xyz.dtype}{first.xyz.shape}, "
      f"labels unlabelled/pepper/peduncle/other = {counts.tolist()}")

# %% Train the paper's detector (HSV + FPFH-33, RBF gamma 0.01, C 100)
cfg = peduncle.config("paper")
cfg.max_samples = args.max_samples
model = peduncle.train([c["path"] for c in train], cfg, progress=bar)
print(f"\ntrained: {model}")
model.save(str(out / "sample.model"))

# %% Score the test clouds through the model's own preprocessing; write them with scores
all_scores, all_labels = [], []
for c in test:
    cloud = peduncle.read_cloud(c["path"])
    scored = model.score(cloud)
    cloud.scores = scored["source_scores"]  # per input point, NaN where preprocessing removed it
    peduncle.write_cloud(str(out / f"{c['id']}.scored.ply"), cloud)
    all_scores.append(scored["scores"])
    all_labels.append(scored["cloud"].labels)
    one = peduncle.evaluate(scored["scores"], scored["cloud"].labels)
    print(f"  {c['id']:<18} {c['colour']:<6} AUC-PR {one['auc_pr']:.3f}  AP {one['average_precision']:.3f}")
scores, labels = np.concatenate(all_scores), np.concatenate(all_labels)
summary = peduncle.evaluate(scores, labels)
print(f"all test clouds: AUC-PR (trapezoid) {summary['auc_pr']:.3f}, AP "
      f"{summary['average_precision']:.3f}, best F1 {summary['best_f1']:.3f} "
      f"({summary['points']} points, {summary['positives']} peduncle)")

# %% The precision-recall curve
curve = peduncle.pr_curve(scores, labels)
np.savetxt(out / "pr.csv", np.column_stack([curve["thresholds"], curve["precision"], curve["recall"]]),
           delimiter=",", header="threshold,precision,recall", comments="")
try:
    os.environ.setdefault("MPLBACKEND", "Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print(f"matplotlib not available: wrote {out / 'pr.csv'}")
else:
    fig, ax = plt.subplots(figsize=(5, 4))
    ax.plot(np.r_[0, curve["recall"]], np.r_[1, curve["precision"]],
            label=f"paper config, AUC {curve['auc_pr']:.3f}")
    ax.set_xlabel("recall")
    ax.set_ylabel("precision")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1.02)
    ax.set_title("Peduncle precision-recall, sample test clouds")
    ax.legend(loc="lower left")
    fig.tight_layout()
    fig.savefig(out / "pr.png", dpi=120)
    print(f"wrote {out / 'pr.png'} and {out / 'pr.csv'}")

# %% Where to cut: the painted peduncle of the first test cloud, posed
poses = peduncle.cutpose(model, peduncle.read_cloud(test[0]["path"]), detections="labels")
for p in poses:
    where = "" if p["cut_point"] is None else f" at {np.round(p['cut_point'], 4).tolist()} m"
    print(f"  pepper {p['id']}: {p['status']}{where} ({p['reason']})")
