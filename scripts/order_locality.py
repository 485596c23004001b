#!/usr/bin/env python3
"""How far apart in memory a scene's touching discs are: for every pair of discs within a
tenth of the largest radius of touching, the index distance j - i, printed as its median,
90th and 99th percentiles and the share below 64 (what a pair loop over the discs' order
reads near i). Usage: scripts/order_locality.py SCENE.json [SCENE.json ...]"""
import json
import sys

for path in sys.argv[1:]:
    discs = json.load(open(path))["discs"]
    p = [(d["pos"][0], d["pos"][1], d["radius"]) for d in discs]
    r = max(q[2] for q in p)
    cell = 2.2 * r
    grid = {}
    for k, (x, y, _) in enumerate(p):
        grid.setdefault((int(x // cell), int(y // cell)), []).append(k)
    gaps = []
    for k, (x, y, rk) in enumerate(p):
        gx, gy = int(x // cell), int(y // cell)
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for j in grid.get((gx + dx, gy + dy), []):
                    reach = rk + p[j][2] + 0.1 * r
                    if j > k and (p[j][0] - x) ** 2 + (p[j][1] - y) ** 2 < reach**2:
                        gaps.append(j - k)
    gaps.sort()
    n = len(gaps)
    print(
        f"{path}: {n} pairs, index distance median {gaps[n // 2]}, p90 {gaps[9 * n // 10]}, "
        f"p99 {gaps[99 * n // 100]}, below 64 {sum(g < 64 for g in gaps) / n:.2f}"
    )
