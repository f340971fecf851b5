#!/usr/bin/env python3
"""Writes the LAMMPS data file of the reference workload (paper Fig. 1a), started segregated.

Tray Lx x Ly = 320 x 16 cm, periodic in x, walls at y = 0 and y = Ly (disk centres confined to
[R, Ly - R], like granmix). Species b (type 1, heavy, 1 g, phi = 0.37) in a band at the bottom,
species s (type 2, light, 0.03 g, phi = 0.41) in a band on top; band heights in proportion to each
species' grain area (as granmix's `segregated` init), so both bands have the same packing.
Each band is a hexagonal-like lattice (rows offset by half a column) spaced so that no two disks
overlap, with a small deterministic jitter; sites left over are removed at random (seeded).
Counts: N_k = round(phi_k Lx Ly / (pi D^2 / 4)) -> 2412 + 2673 = 5085.
Units: cgs (cm, g, s). Data file columns (atom_style sphere): id type diameter density x y z.
The density column is a placeholder; in.fig1a sets the per-type masses with `set type ... mass`.

usage: make_data.py [output=data.fig1a] [--lx 320] [--seed 12345]
"""
import math
import random
import sys

D = 1.0
R = D / 2


def band_sites(n, lx, y0, y1, rng, margin=0.03, jitter=0.01):
    """n disk centres in x in [0, lx), y in [y0 + R, y1 - R], pairwise distance >= D + margin."""
    h = (y1 - R) - (y0 + R)
    best = None
    for nr in range(1, 200):
        nc = math.ceil(n / nr)
        dx = lx / nc
        dy = h / (nr - 1) if nr > 1 else 0.0
        if nr > 1 and dy < 0.5:
            break
        dmin = min(dx, math.hypot(dx / 2, dy) if nr > 1 else dx)
        if dmin >= D + margin + 2 * jitter * math.sqrt(2):
            # prefer the arrangement with the largest nearest distance
            if best is None or dmin > best[0]:
                best = (dmin, nr, nc, dx, dy)
    if best is None:
        raise SystemExit(f"cannot place {n} disks in the band [{y0}, {y1}] without overlap")
    _, nr, nc, dx, dy = best
    sites = []
    for r in range(nr):
        y = y0 + R + r * dy if nr > 1 else 0.5 * (y0 + y1)
        off = 0.5 * dx * (r % 2)
        for c in range(nc):
            sites.append(((c * dx + off) % lx, y))
    rng.shuffle(sites)
    sites = sites[:n]
    out = []
    for x, y in sites:
        x = (x + rng.uniform(-jitter, jitter)) % lx
        y = min(max(y + rng.uniform(-jitter, jitter), y0 + R), y1 - R)
        out.append((x, y))
    return out, (nr, nc, dx, dy)


def main(argv):
    out = "data.fig1a"
    lx, ly, seed = 320.0, 16.0, 12345
    phis = (0.37, 0.41)
    args = list(argv)
    while args:
        a = args.pop(0)
        if a == "--lx":
            lx = float(args.pop(0))
        elif a == "--seed":
            seed = int(args.pop(0))
        elif a in ("-h", "--help"):
            print(__doc__)
            return 0
        else:
            out = a
    rng = random.Random(seed)
    counts = [round(p * lx * ly / (math.pi * D * D / 4)) for p in phis]
    hb = ly * phis[0] / sum(phis)  # band boundary
    gap = 0.02  # keeps the two bands' facing rows apart (no contact at t = 0)
    pb, gb = band_sites(counts[0], lx, 0.0, hb - gap, rng)
    ps, gs = band_sites(counts[1], lx, hb + gap, ly, rng)
    # check: no overlaps anywhere (cell list, periodic in x)
    pts = [(x, y, 1) for x, y in pb] + [(x, y, 2) for x, y in ps]
    cells = {}
    for k, (x, y, _) in enumerate(pts):
        cells.setdefault((int(x // 1.0), int(y // 1.0)), []).append(k)
    ncx = int(lx // 1.0)
    dmin = 1e9
    for (cx, cy), ks in cells.items():
        for ox in (-1, 0, 1):
            for oy in (-1, 0, 1):
                key = ((cx + ox) % ncx, cy + oy)
                for k in ks:
                    for m in cells.get(key, ()):
                        if m <= k:
                            continue
                        ddx = pts[k][0] - pts[m][0]
                        ddx -= lx * round(ddx / lx)
                        dmin = min(dmin, math.hypot(ddx, pts[k][1] - pts[m][1]))
    if dmin < D:
        raise SystemExit(f"overlap in the initial state: min distance {dmin}")
    with open(out, "w") as f:
        f.write(f"granmix reference workload (Fig. 1a), segregated: {counts[0]} b + {counts[1]} s, "
                f"min centre distance {dmin:.4f} cm, seed {seed}\n\n")
        f.write(f"{len(pts)} atoms\n2 atom types\n\n")
        f.write(f"0 {lx:.10g} xlo xhi\n0 {ly:.10g} ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n")
        for k, (x, y, t) in enumerate(pts, 1):
            f.write(f"{k} {t} {D:g} 1.0 {x:.8f} {y:.8f} 0.0\n")
    sys.stderr.write(f"{out}: {counts[0]} b (rows x cols {gb[0]}x{gb[1]}) + {counts[1]} s "
                     f"({gs[0]}x{gs[1]}) = {len(pts)} disks, band boundary y = {hb:.4f} cm, "
                     f"min distance {dmin:.4f} cm\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
