#!/usr/bin/env python3
"""The rebuild-heavy workload beside the shared static one: the shared bed's 20 000 spheres (r = 0.01 m)
on a loose lattice filling a box 1.1 x 0.88 x 0.6 m, each with a random velocity (every component
normal, 3 m/s standard deviation, seeded), falling and colliding under gravity. A sphere moves half
the skin (0.001 m) in about 300 steps of 1e-6 s, so the neighbour lists are rebuilt every few hundred
steps, against none in the static bed.

Writes OUT.data (LAMMPS/LIGGGHTS data file), OUT.txt (x y z r vx vy vz, for benchWorkload) and OUT.box.
usage: makePour.py OUT [N] [SEED]"""
import random
import sys

out = sys.argv[1]
count = int(sys.argv[2]) if len(sys.argv) > 2 else 20000
rng = random.Random(int(sys.argv[3]) if len(sys.argv) > 3 else 1)
lx, ly, lz, r, rho, spread = 1.1, 0.88, 0.6, 0.01, 2600.0, 3.0
nx, ny = 35, 28
nz = -(-count // (nx * ny))
gap = [lx / nx, ly / ny, lz / nz]
if min(gap) < 2.2 * r:
    sys.exit("makePour.py: %d spheres do not fit the box loosely" % count)
spheres = []
for k in range(nz):
    for j in range(ny):
        for i in range(nx):
            if len(spheres) == count:
                break
            x = [(i + 0.5) * gap[0], (j + 0.5) * gap[1], (k + 0.5) * gap[2]]
            v = [rng.gauss(0.0, spread) for _ in range(3)]
            spheres.append(x + v)
with open(out + ".data", "w") as f:
    f.write("rebuild-heavy benchmark: %d spheres on a loose lattice with random velocities (makePour.py)\n\n" % count)
    f.write("%d atoms\n2 atom types\n\n0 %.10g xlo xhi\n0 %.10g ylo yhi\n0 %.10g zlo zhi\n\nAtoms\n\n" % (count, lx, ly, lz))
    for n, s in enumerate(spheres, 1):
        f.write("%d 1 %.10g %.10g %.16g %.16g %.16g\n" % (n, 2 * r, rho, s[0], s[1], s[2]))
    f.write("\nVelocities\n\n")
    for n, s in enumerate(spheres, 1):
        f.write("%d %.16g %.16g %.16g 0 0 0\n" % (n, s[3], s[4], s[5]))
with open(out + ".txt", "w") as f:
    for s in spheres:
        f.write("%.16g %.16g %.16g %.16g %.16g %.16g %.16g\n" % (s[0], s[1], s[2], r, s[3], s[4], s[5]))
with open(out + ".box", "w") as f:
    f.write("%.10g %.10g %.10g\n" % (lx, ly, lz))
print("wrote %d spheres, box %.4g x %.4g x %.4g, lattice %d x %d x %d" % (count, lx, ly, lz, nx, ny, nz))
