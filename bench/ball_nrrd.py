#!/usr/bin/env python3
"""A uint8 NRRD (raw) of concentric shells: v = 127.5 (1 + cos(8 pi r)) inside the unit ball, 0
outside, on a grid of NX x NY x NZ voxels over [-1, 1] on each axis (so a grid longer on one axis
holds stretched shells), with spacing 1 / NX on every axis. Written a slice at a time (a 1536^3
file is 3.6 GB). Used by bench/scaling.sh, bench/mpi_pieces.sh and tests/mpi/test_mpi_data.sh.

Usage: ball_nrrd.py PATH NX [NY NZ]
"""
import sys

import numpy as np


def main():
    path, nx = sys.argv[1], int(sys.argv[2])
    ny, nz = (int(sys.argv[3]), int(sys.argv[4])) if len(sys.argv) > 4 else (nx, nx)
    step = 1.0 / nx
    with open(path, "wb") as f:
        f.write(f"NRRD0004\ntype: uint8\ndimension: 3\nsizes: {nx} {ny} {nz}\nencoding: raw\n"
                f"spacings: {step} {step} {step}\n\n".encode())
        cx = (np.arange(nx) + 0.5) / nx * 2.0 - 1.0
        cy = (np.arange(ny) + 0.5) / ny * 2.0 - 1.0
        x, y = np.meshgrid(cx, cy, indexing="xy")
        for z in (np.arange(nz) + 0.5) / nz * 2.0 - 1.0:
            r = np.sqrt(x * x + y * y + z * z)
            v = np.where(r < 1.0, 127.5 * (1.0 + np.cos(8.0 * np.pi * r)), 0.0)
            f.write(v.astype(np.uint8).tobytes())


if __name__ == "__main__":
    main()
