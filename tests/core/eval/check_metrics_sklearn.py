#!/usr/bin/env python3
"""Cross-checks peduncle_core's PR AUC (trapezoid) and average precision against Debian's
scikit-learn: auc(recall, precision) over precision_recall_curve, and average_precision_score,
on random scores with many ties. Exits 0 when they agree to 1e-9; fails (exit 1) when
scikit-learn is not installed: the reference is part of the suite, not optional
(.ci/install-deps.sh installs python3-sklearn).

Guards against: a wrong tie rule, interpolation or end point in the PR curve, AUC or AP.

    /usr/bin/python3 tests/core/eval/check_metrics_sklearn.py build/tests/core/peduncle_metrics_tool
"""
import random
import subprocess
import sys

try:
    import numpy as np
    from sklearn.metrics import auc, average_precision_score, precision_recall_curve
except ImportError:
    print("FAIL: scikit-learn is not installed for " + sys.executable +
          " (bash .ci/install-deps.sh, or apt-get install python3-sklearn)")
    sys.exit(1)


def main():
    tool = sys.argv[1]
    rng = random.Random(2017)
    worst = 0.0
    cases = 0
    for trial in range(60):
        n = rng.choice([5, 17, 200, 3000])
        levels = rng.choice([3, 10, 1000, None])  # few distinct scores -> many ties
        scores, labels = [], []
        for _ in range(n):
            y = 1 if rng.random() < rng.choice([0.05, 0.3, 0.6]) else 0
            s = rng.gauss(0.8 * y, 1.0)
            if levels:
                s = round(s * levels / 4) / (levels / 4)
            scores.append(float(f"{s:.6g}"))  # exactly representable as float32 text
            labels.append(y)
        if sum(labels) == 0:
            labels[0] = 1
        text = "".join(f"{s:.9g},{y}\n" for s, y in zip(scores, labels))
        out = subprocess.run([tool], input=text, capture_output=True, text=True, check=True)
        ours_auc, ours_ap = (float(v) for v in out.stdout.split())
        # Score the same float32 values sklearn sees.
        s32 = np.array(scores, dtype=np.float32)
        precision, recall, _ = precision_recall_curve(labels, s32)
        ref_auc = auc(recall, precision)
        ref_ap = average_precision_score(labels, s32)
        worst = max(worst, abs(ours_auc - ref_auc), abs(ours_ap - ref_ap))
        cases += 1
        if abs(ours_auc - ref_auc) > 1e-9 or abs(ours_ap - ref_ap) > 1e-9:
            print(f"MISMATCH trial {trial}: auc {ours_auc} vs {ref_auc}, ap {ours_ap} vs {ref_ap}")
            sys.exit(1)
    print(f"{cases} cases agree with scikit-learn; largest difference {worst:.3g}")


if __name__ == "__main__":
    main()
