#!/usr/bin/env python3
"""How far can any classifier over the learned stop's scalar inputs go?

Reads the `pairs.csv` that `qnav train-stop` writes (one row per (goal, detection) candidate:
its label, whether its scene is held out, and the scalar inputs by name) and fits gradient-
boosted trees (logistic loss, depth-3 trees on quantile thresholds) on the training rows. It
prints the held-out F1 at probability 0.5 and, as an upper bound, the best F1 over thresholds
chosen on the held-out rows themselves. If a flexible classifier on the same inputs stays far
below a goal, the inputs (the encoders behind them), not the head, are what limit the stop.

Standard library only; deterministic (no sampling). Usage:
    scripts/stop_inputs_bound.py results/train_stop/NAME/pairs.csv [--rounds 150] [--depth 3]
"""
import argparse
import csv
import math

INPUTS = ['observation_similarity', 'object_similarity', 'semantic_similarity', 'detection_score', 'mask_share',
          'median_depth', 'box_distance', 'recognition_similarity', 'context_similarity', 'match_count']


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('pairs')
    ap.add_argument('--rounds', type=int, default=150)
    ap.add_argument('--depth', type=int, default=3)
    ap.add_argument('--bins', type=int, default=24)
    ap.add_argument('--rate', type=float, default=0.1)
    a = ap.parse_args()
    rows = list(csv.DictReader(open(a.pairs)))
    names = [n for n in INPUTS if rows and n in rows[0]]
    if not rows or not names:
        raise SystemExit(f'{a.pairs}: no rows with the learned stop\'s inputs ({", ".join(INPUTS)})')
    x = [[float(r[n]) for n in names] for r in rows]
    y = [int(r['label']) for r in rows]
    train = [i for i, r in enumerate(rows) if r['held_out'] == '0']
    held = [i for i, r in enumerate(rows) if r['held_out'] == '1']
    thresholds = []
    for j in range(len(names)):
        v = sorted(x[i][j] for i in train)
        thresholds.append(sorted({v[k * len(v) // a.bins] for k in range(1, a.bins)}))

    def fit(idx, g, h, depth):
        G, H = sum(g[i] for i in idx), sum(h[i] for i in idx)
        if depth == 0 or len(idx) < 10:
            return ('leaf', -G / (H + 1.0))
        best = None
        for j in range(len(names)):
            for t in thresholds[j]:
                gl = hl = 0.0
                for i in idx:
                    if x[i][j] <= t:
                        gl += g[i]
                        hl += h[i]
                gr, hr = G - gl, H - hl
                if hl < 2 or hr < 2:
                    continue
                gain = gl * gl / (hl + 1) + gr * gr / (hr + 1) - G * G / (H + 1)
                if best is None or gain > best[0]:
                    best = (gain, j, t)
        if best is None:
            return ('leaf', -G / (H + 1.0))
        _, j, t = best
        return ('split', j, t, fit([i for i in idx if x[i][j] <= t], g, h, depth - 1),
                fit([i for i in idx if x[i][j] > t], g, h, depth - 1))

    def predict(tree, v):
        while tree[0] == 'split':
            tree = tree[3] if v[tree[1]] <= tree[2] else tree[4]
        return tree[1]

    def f1(idx, margin):
        tp = sum(1 for i in idx if score[i] > margin and y[i])
        fp = sum(1 for i in idx if score[i] > margin and not y[i])
        fn = sum(1 for i in idx if score[i] <= margin and y[i])
        return 2 * tp / max(1, 2 * tp + fp + fn), tp, fp, fn

    print(f'{a.pairs}: {len(train)} training candidates ({sum(y[i] for i in train)} positive), '
          f'{len(held)} held out ({sum(y[i] for i in held)} positive); inputs: {", ".join(names)}')
    score = [0.0] * len(rows)
    for r in range(1, a.rounds + 1):
        p = [1 / (1 + math.exp(-s)) for s in score]
        g = [p[i] - y[i] for i in range(len(rows))]
        h = [p[i] * (1 - p[i]) for i in range(len(rows))]
        tree = fit(train, g, h, a.depth)
        for i in range(len(rows)):
            score[i] += a.rate * predict(tree, x[i])
        if r % 25 == 0 or r == a.rounds:
            at_half = f1(held, 0.0)
            best = max(f1(held, k * 0.25 - 4)[0] for k in range(33))
            print(f'round {r}: train F1 {f1(train, 0.0)[0]:.3f}; held-out F1 at 0.5 {at_half[0]:.3f} '
                  f'(TP {at_half[1]}, FP {at_half[2]}, FN {at_half[3]}); best over held-out thresholds {best:.3f}')


if __name__ == '__main__':
    main()
