#!/usr/bin/env python3
"""The learned classifiers' peers on the same samples.

Reads the pixels `groundseg train --export DIR` wrote (DIR/train.csv,
DIR/test.csv: the integer feature vector, label, frame) and trains
  - scikit-learn's HistGradientBoostingClassifier with the settings of
    `groundseg train --model boosted` (60 trees of 15 leaves, rate 0.15,
    min 40 samples a leaf, L2 1.0, 255 bins, no early stopping), and
  - Weka's REPTree with its defaults (Debian's weka package),
then prints each one's accuracy and balanced accuracy on test.csv, to set
beside what `groundseg train --test` prints for the same samples.

    python3 tools/peers.py DIR [--weka /usr/share/java/weka.jar]
"""
import argparse
import csv
import os
import subprocess
import sys
import tempfile


def read(path):
    with open(path) as f:
        r = csv.reader(f)
        header = next(r)
        rows = [list(map(int, row)) for row in r]
    x = [row[:-2] for row in rows]
    y = [row[-2] for row in rows]
    return header[:-2], x, y


def scores(y, p):
    right = [0, 0]
    total = [0, 0]
    for a, b in zip(y, p):
        total[a] += 1
        right[a] += int(a == b)
    acc = (right[0] + right[1]) / max(1, len(y))
    bal = 0.5 * (right[0] / max(1, total[0]) + right[1] / max(1, total[1]))
    return acc, bal


def sklearn_peer(xtr, ytr, xte, yte):
    from sklearn.ensemble import HistGradientBoostingClassifier
    m = HistGradientBoostingClassifier(
        max_iter=60, max_leaf_nodes=15, learning_rate=0.15, min_samples_leaf=40,
        l2_regularization=1.0, max_bins=255, early_stopping=False, random_state=1)
    m.fit(xtr, ytr)
    return scores(yte, m.predict(xte))


def arff(path, names, x, y):
    with open(path, "w") as f:
        f.write("@relation groundseg\n")
        for n in names:
            f.write(f"@attribute {n} numeric\n")
        f.write("@attribute class {0,1}\n@data\n")
        for row, label in zip(x, y):
            f.write(",".join(map(str, row)) + f",{label}\n")


def weka_peer(jar, names, xtr, ytr, xte, yte):
    with tempfile.TemporaryDirectory() as d:
        tr, te = os.path.join(d, "train.arff"), os.path.join(d, "test.arff")
        arff(tr, names, xtr, ytr)
        arff(te, names, xte, yte)
        # `-p 0`: one line of predictions per test instance (Weka 3.6 and later).
        out = subprocess.run(
            ["java", "-Xmx8g", "-cp", jar, "weka.classifiers.trees.REPTree",
             "-t", tr, "-T", te, "-p", "0"],
            capture_output=True, text=True, check=True)
        preds = []
        for line in out.stdout.splitlines():
            parts = line.split()
            if len(parts) >= 3 and parts[0].isdigit() and ":" in parts[2]:
                preds.append(int(parts[2].split(":")[1]))
        if len(preds) != len(yte):
            sys.exit(f"weka: read {len(preds)} predictions for {len(yte)} samples:\n{out.stdout[-2000:]}")
        return scores(yte, preds)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir")
    ap.add_argument("--weka", default="/usr/share/java/weka.jar")
    ap.add_argument("--skip-weka", action="store_true")
    a = ap.parse_args()
    names, xtr, ytr = read(os.path.join(a.dir, "train.csv"))
    _, xte, yte = read(os.path.join(a.dir, "test.csv"))
    print(f"{len(ytr)} training and {len(yte)} test samples, {len(names)} features")
    acc, bal = sklearn_peer(xtr, ytr, xte, yte)
    print(f"scikit-learn HistGradientBoostingClassifier: accuracy {acc:.3f}, balanced {bal:.3f}")
    if not a.skip_weka:
        acc, bal = weka_peer(a.weka, names, xtr, ytr, xte, yte)
        print(f"Weka REPTree (defaults): accuracy {acc:.3f}, balanced {bal:.3f}")


if __name__ == "__main__":
    main()
