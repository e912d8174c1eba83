#!/usr/bin/python3
"""Tile a periodic granmod packing M x M x M times (benchmark input, not analysis).

A periodic packing repeated along its lattice vectors is again a periodic packing in mechanical
equilibrium, with the same contacts and springs: the same physics at M^3 times the size, for
measuring how throughput and thread scaling change with N.

    /usr/bin/python3 bench/tile_packing.py IN.json OUT.json M
"""
import json
import sys

import numpy as np


def tile(packing, m):
    lattice = np.array(packing["cell"]["lattice_rows"], float)
    # The cell vectors are lattice_rows's columns (the packing file's convention): as rows here.
    vectors = lattice.T
    particles = packing["particles"]
    n = len(particles["x"])
    positions = np.stack([particles["x"], particles["y"], particles["z"]], axis=1)
    tiles = [(a, b, c) for a in range(m) for b in range(m) for c in range(m)]
    tile_number = {t: k for k, t in enumerate(tiles)}

    tiled = {key: [] for key in particles}
    for k, t in enumerate(tiles):
        moved = positions + np.array(t, float) @ vectors
        for key, column in particles.items():
            if key == "id":
                tiled[key] += [int(v) + k * n for v in column]
            elif key in ("x", "y", "z"):
                tiled[key] += moved[:, "xyz".index(key)].tolist()
            else:
                tiled[key] += list(column)

    # A contact's `second` sits in the tile its periodic image (in the small cell) points to.
    contacts = packing["contacts"]
    first = np.array(contacts["first"], int)
    second = np.array(contacts["second"], int)
    branch = np.stack([contacts["branch_x"], contacts["branch_y"], contacts["branch_z"]], axis=1)
    image = np.rint((positions[first] + branch - positions[second]) @ np.linalg.inv(vectors)).astype(int)
    tiled_contacts = {key: [] for key in contacts}
    for k, t in enumerate(tiles):
        second_tile = (np.array(t) + image) % m
        second_number = np.array([tile_number[tuple(v)] for v in second_tile])
        for key, column in contacts.items():
            if key == "first":
                tiled_contacts[key] += (first + k * n).tolist()
            elif key == "second":
                tiled_contacts[key] += (second + second_number * n).tolist()
            else:
                tiled_contacts[key] += list(column)

    out = dict(packing)
    out["particles"] = tiled
    out["contacts"] = tiled_contacts
    out["cell"] = dict(packing["cell"], lattice_rows=(m * lattice).tolist(), volume=packing["cell"]["volume"] * m**3)
    out["provenance"] = dict(packing.get("provenance", {}), tiled=f"{m} x {m} x {m} copies, bench/tile_packing.py")
    return out


def main():
    if len(sys.argv) != 4:
        sys.exit("usage: tile_packing.py IN.json OUT.json M   (M >= 1, whole number)")
    try:
        m = int(sys.argv[3])
    except ValueError:
        m = 0
    if m < 1:
        print(f"tile_packing: M must be a whole number >= 1, got {sys.argv[3]!r}", file=sys.stderr)
        sys.exit(2)
    with open(sys.argv[1]) as f:
        packing = json.load(f)
    with open(sys.argv[2], "w") as f:
        json.dump(tile(packing, m), f)


if __name__ == "__main__":
    main()
