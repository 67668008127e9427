"""Renders the protein scene from Python and plots its electrostatic potential along a line.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/protein_potential.py [OUTDIR]

Typed: `mypy --strict` accepts it (the test suite checks).

Writes OUTDIR/protein.png (the render) and OUTDIR/potential_line.png (the plot); OUTDIR
defaults to "out". docs/python.md walks through it; the test suite runs it.
"""

import os
import sys
from typing import Any

import matplotlib

matplotlib.use("Agg")  # files, no window
import matplotlib.pyplot as plt
import numpy as np

import strata

out = sys.argv[1] if len(sys.argv) > 1 else "out"
os.makedirs(out, exist_ok=True)

# 1. The shipped workspace, rendered smaller than it is saved.
net = strata.load(os.path.join(strata.paths()["workspaces"], "protein.json"))
net["collect"].size = (400, 400)
net.output_directory = out
net.run("compose")
image = net.image("compose.image")  # output() for typed code: a strata.Image or an error
image.save(os.path.join(out, "protein.png"))
print(f"rendered {image.width}x{image.height}, "
      f"{net['compose'].statistics()['fragments']} fragments")

# 2. The potential (kT/e) as a numpy array with its grid: array[z, y, x], world = origin +
#    index * spacing (the grid is axis-aligned).
potential = net.volume("potential.volume")
values = potential.array
origin, spacing = np.array(potential.origin), np.array(potential.spacing)
molecule = net.molecule("charges.molecule")
print(f"potential grid {potential.dimensions}, {len(molecule.elements)} atoms, "
      f"net charge {molecule.net_charge:+.2f} e")


def trilinear(points: Any) -> Any:
    """The potential at world points (N, 3), interpolated as the ray caster does."""
    f = (points - origin) / spacing  # fractional (x, y, z) indices
    i = np.clip(np.floor(f).astype(int), 0, np.array(potential.dimensions) - 2)
    t = f - i
    result = np.zeros(len(points))
    for dz in (0, 1):
        for dy in (0, 1):
            for dx in (0, 1):
                w = ((t[:, 0] if dx else 1 - t[:, 0]) * (t[:, 1] if dy else 1 - t[:, 1]) *
                     (t[:, 2] if dz else 1 - t[:, 2]))
                result += w * values[i[:, 2] + dz, i[:, 1] + dy, i[:, 0] + dx]
    return result


# 3. Along the line through the molecule's centre, parallel to x, across the whole grid.
centre = molecule.positions.mean(axis=0)
first = origin[0]
last = origin[0] + spacing[0] * (potential.dimensions[0] - 1)
x = np.linspace(first, last, 400)
line = np.column_stack([x, np.full_like(x, centre[1]), np.full_like(x, centre[2])])
phi = trilinear(line)

fig, ax = plt.subplots(figsize=(7, 3.2))
ax.plot(x - centre[0], phi, color="black", linewidth=1.2)
ax.axhline(0.0, color="grey", linewidth=0.6)
ax.set_xlabel("x − molecule centre (Å)")
ax.set_ylabel("potential (kT/e)")
ax.set_title("Screened Coulomb potential (0.15 M) of hca-bind_hca.pqr along x")
fig.tight_layout()
fig.savefig(os.path.join(out, "potential_line.png"), dpi=120)
print(f"potential along the line: {phi.min():+.2f} to {phi.max():+.2f} kT/e")
