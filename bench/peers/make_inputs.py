#!/usr/bin/env python3
"""Writes the peers' inputs, each in its own input language, from the neutral problem
file that `peer_problem --write` produces (format: bench/peer_problem.cpp).

    make_inputs.py PROBLEM OUTDIR --steps S [--lammps-steps S] [--esys-steps S]
                   [--yade-steps S]

Writes OUTDIR/lammps/{in.bench,data.bench}, OUTDIR/esys/bench.py and
OUTDIR/yade/bench.py. Every peer gets the same particles (positions, radii, masses,
initial velocities), the same bonds (rest length and stiffnesses of each bond, or
the means of stiffness classes where a peer takes one value per group), the same
contact stiffness and friction, the same time step and no walls or gravity.
Each script times only its stepping loop and reports it on a line
    PEER_TIMING steps=S seconds=X
(LAMMPS reports its own "Loop time" line instead.) Python 3 standard library only.
"""
import argparse
import math
import os


class Problem:
    def __init__(self, path):
        with open(path) as f:
            lines = f.read().split("\n")
        if not lines[0].startswith("hfdem-peer-problem 1"):
            raise SystemExit(f"{path}: not a peer problem file")
        self.scalars = {}
        k = 1
        while True:
            name, value = lines[k].split()
            k += 1
            if name == "particles":
                n = int(value)
                break
            self.scalars[name] = float(value)
        self.particles = [tuple(map(float, lines[k + i].split())) for i in range(n)]
        k += n
        name, value = lines[k].split()
        assert name == "bonds"
        m = int(value)
        k += 1
        self.bonds = []
        for i in range(m):
            f = lines[k + i].split()
            self.bonds.append((int(f[0]), int(f[1])) + tuple(map(float, f[2:])))

    def __getattr__(self, name):
        try:
            return self.scalars[name]
        except KeyError:
            raise AttributeError(name)

    def bounds(self, margin):
        xs = [p[0] for p in self.particles]
        ys = [p[1] for p in self.particles]
        rmax = max(p[2] for p in self.particles)
        return (min(xs) - rmax - margin, max(xs) + rmax + margin,
                min(ys) - rmax - margin, max(ys) + rmax + margin)

    def radius_range(self):
        r = [p[2] for p in self.particles]
        return min(r), max(r)

    def stiffness_classes(self, count):
        """Bonds grouped into `count` classes of equal size by k_n: for each class,
        (bond indices, mean k_n, mean k_s, mean k_theta)."""
        order = sorted(range(len(self.bonds)), key=lambda b: self.bonds[b][3])
        classes = []
        for c in range(count):
            members = order[c * len(order) // count:(c + 1) * len(order) // count]
            if not members:
                continue
            mean = [sum(self.bonds[b][col] for b in members) / len(members) for col in (3, 4, 5)]
            classes.append((members, *mean))
        return classes


def write_lammps(problem, outdir, steps):
    """True 2D: atom_style sphere + bond, per-bond harmonic springs (one bond type per
    bond: its own k and r0), gran/hooke/history contacts, nve/sphere disc, enforce2d."""
    os.makedirs(outdir, exist_ok=True)
    p, bonds = problem.particles, problem.bonds
    x_lo, x_hi, y_lo, y_hi = problem.bounds(margin=0.005)
    with open(os.path.join(outdir, "data.bench"), "w") as f:
        f.write("hfdem peer problem: bonded disks\n\n")
        f.write(f"{len(p)} atoms\n{len(bonds)} bonds\n1 atom types\n{len(bonds)} bond types\n\n")
        f.write(f"{x_lo!r} {x_hi!r} xlo xhi\n{y_lo!r} {y_hi!r} ylo yhi\n-0.5 0.5 zlo zhi\n\n")
        # E = K (r - r0)^2: the force is 2 K (r - r0), so K = k_n / 2.
        f.write("Bond Coeffs # harmonic\n\n")
        for b, bond in enumerate(bonds):
            f.write(f"{b + 1} {0.5 * bond[3]!r} {bond[2]!r}\n")
        # atom_style hybrid sphere bond: id type x y z diameter density molecule. The
        # density is chosen so that LAMMPS's mass (4/3 pi r^3 rho) is hfdem's disk mass.
        f.write("\nAtoms # hybrid\n\n")
        for k, (x, y, r, m, vx, vy) in enumerate(p):
            rho = m / (4.0 / 3.0 * math.pi * r ** 3)
            f.write(f"{k + 1} 1 {x!r} {y!r} 0 {2 * r!r} {rho!r} 1\n")
        f.write("\nVelocities\n\n")
        for k, (x, y, r, m, vx, vy) in enumerate(p):
            f.write(f"{k + 1} {vx!r} {vy!r} 0 0 0 0\n")
        f.write("\nBonds\n\n")
        for b, bond in enumerate(bonds):
            f.write(f"{b + 1} {b + 1} {bond[0] + 1} {bond[1] + 1}\n")

    mean_mass = sum(q[3] for q in p) / len(p)
    kn, ks = problem.contact_normal_stiffness, problem.contact_shear_stiffness
    # hfdem's contact dashpot C_n = beta 2 sqrt(m_ij k_n), m_ij = 2 m_i m_j / (m_i + m_j);
    # LAMMPS's is m_eff gamma_n with m_eff = m_ij / 2: gamma_n = 4 beta sqrt(k_n / m_ij).
    gamma_n = 4.0 * problem.damping_beta * math.sqrt(kn / mean_mass)
    gamma_t = gamma_n * math.sqrt(ks / kn)
    rmin, _ = problem.radius_range()
    with open(os.path.join(outdir, "in.bench"), "w") as f:
        f.write(f"""# hfdem peer problem: bonded disks, no walls, no gravity
units si
dimension 2
boundary f f p
atom_style hybrid sphere bond
atom_modify map array
newton off
comm_modify vel yes
bond_style harmonic
special_bonds lj 0 1 1
read_data data.bench
pair_style gran/hooke/history {kn!r} {ks!r} {gamma_n!r} {gamma_t!r} {problem.friction!r} 1
pair_coeff * *
neighbor {0.5 * rmin!r} bin
neigh_modify delay 0 every 1 check yes
fix integrate all nve/sphere disc
fix plane all enforce2d
timestep {problem.time_step!r}
variable total_mass equal mass(all)
thermo_style custom step atoms v_total_mass ke
thermo {steps}
run {steps}
""")


def write_esys(problem, outdir, steps, classes=16):
    """2D rotational bonds (RotBondPrms, spring constants: scaling=False) in `classes`
    stiffness classes, RotFrictionPrms contacts excluded on bonded pairs."""
    os.makedirs(outdir, exist_ok=True)
    p = problem.particles
    x_lo, x_hi, y_lo, y_hi = problem.bounds(margin=0.005)
    rmin, rmax = problem.radius_range()
    groups = problem.stiffness_classes(classes)
    tag_of = [0] * len(problem.bonds)
    for tag, (members, *_ignored) in enumerate(groups):
        for b in members:
            tag_of[b] = tag
    with open(os.path.join(outdir, "particles.txt"), "w") as f:
        for x, y, r, m, vx, vy in p:
            f.write(f"{x!r} {y!r} {r!r} {m!r} {vx!r} {vy!r}\n")
    with open(os.path.join(outdir, "bonds.txt"), "w") as f:
        for b, bond in enumerate(problem.bonds):
            f.write(f"{bond[0]} {bond[1]} {tag_of[b]}\n")
    group_lines = "\n".join(f"    ({tag}, {kn!r}, {ks!r}, {kr!r}),"
                            for tag, (_, kn, ks, kr) in enumerate(groups))
    with open(os.path.join(outdir, "bench.py"), "w") as f:
        f.write(f"""# hfdem peer problem in ESyS-Particle: bonded disks, no walls, no gravity.
# Run: mpirun -np W+1 esysparticle bench.py W
import os
import sys
import time

from esys.lsm import (InteractionScalarFieldSaverPrms, LsmMpi, ParticleScalarFieldSaverPrms,
                      RotBondPrms, RotFrictionPrms, RotSphere)
from esys.lsm.geometry import TaggedIdConnection
from esys.lsm.util import BoundingBox, Vec3

here = os.path.dirname(os.path.abspath(__file__))
workers = int(sys.argv[1]) if len(sys.argv) > 1 else 1
steps = {steps}
sim = LsmMpi(numWorkerProcesses=workers, mpiDimList=[workers, 1, 1])
sim.initNeighbourSearch(particleType="RotSphere", gridSpacing={2.5 * rmax!r},
                        verletDist={0.5 * rmin!r})
sim.setSpatialDomain(BoundingBox(Vec3({x_lo!r}, {y_lo!r}, 0.0), Vec3({x_hi!r}, {y_hi!r}, 0.0)))
sim.force2dComputations(True)
sim.setTimeStepSize({problem.time_step!r})
sim.setNumTimeSteps(steps)

particles = []
with open(os.path.join(here, "particles.txt")) as f:
    for k, line in enumerate(f):
        x, y, r, m, vx, vy = map(float, line.split())
        s = RotSphere(id=k, posn=Vec3(x, y, 0.0), radius=r, mass=m)
        s.setLinearVelocity(Vec3(vx, vy, 0.0))
        particles.append(s)
sim.createParticles(particles)  # in one call: one at a time is very slow

huge = 1e30  # unbreakable bonds
# (tag, k_n, k_s, k_theta): the means of the bonds' stiffness classes.
classes = [
{group_lines}
]
connections = []  # before the bond groups: a group takes the connections of its tag
with open(os.path.join(here, "bonds.txt")) as f:
    for line in f:
        i, j, tag = map(int, line.split())
        connections.append(TaggedIdConnection(i, j, tag))
sim.createConnections(connections)
for tag, kn, ks, kr in classes:
    sim.createInteractionGroup(RotBondPrms(name="bonds%d" % tag, normalK=kn, shearK=ks,
                                           torsionK=kr, bendingK=kr, normalBrkForce=huge,
                                           shearBrkForce=huge, torsionBrkForce=huge,
                                           bendingBrkForce=huge, tag=tag, scaling=False))
sim.createInteractionGroup(RotFrictionPrms(name="friction", normalK={problem.contact_normal_stiffness!r},
                                           dynamicMu={problem.friction!r}, staticMu={problem.friction!r},
                                           shearK={problem.contact_shear_stiffness!r}, scaling=False))
for tag, *_ignored in classes:
    sim.createExclusion("bonds%d" % tag, "friction")

# Checks, written on the first and the last step only: the kinetic energy and the
# number of bonds (bonds_count.dat: one sum over the classes per line).
sim.createFieldSaver(ParticleScalarFieldSaverPrms(fieldName="e_kin", fileName="e_kin.dat",
                                                  fileFormat="SUM", beginTimeStep=1,
                                                  endTimeStep=steps, timeStepIncr=steps - 1))
for tag, *_ignored in classes:
    sim.createFieldSaver(InteractionScalarFieldSaverPrms(
        interactionName="bonds%d" % tag, fieldName="count", fileName="bonds%d_count.dat" % tag,
        fileFormat="SUM", beginTimeStep=1, endTimeStep=steps, timeStepIncr=steps - 1))

start = time.perf_counter()
sim.run()
seconds = time.perf_counter() - start
print("PEER_TIMING steps=%d seconds=%.6f" % (steps, seconds), flush=True)
bonds = 0
for tag, *_ignored in classes:
    with open("bonds%d_count.dat" % tag) as f:
        bonds += int(round(float(f.read().split()[-1])))
print("PEER_INFO bonds=%d intact_bonds=%d" % (len(connections), bonds), flush=True)
os._exit(0)  # a second run() or exit() hangs in this build: force the exit
""")


def write_yade(problem, outdir, steps):
    """3D monolayer of spheres with blockedDOFs='zXY' (YADE is 3D only): CohFrictMat,
    the bonds as cohesive interactions whose k_n, k_s, k_r are set to each bond's own
    stiffnesses, and hfdem's disk masses and inertias on the bodies."""
    os.makedirs(outdir, exist_ok=True)
    p = problem.particles
    rmin, rmax = problem.radius_range()
    with open(os.path.join(outdir, "particles.txt"), "w") as f:
        for x, y, r, m, vx, vy in p:
            f.write(f"{x!r} {y!r} {r!r} {m!r} {vx!r} {vy!r}\n")
    with open(os.path.join(outdir, "bonds.txt"), "w") as f:
        for i, j, l0, kn, ks, kr in problem.bonds:
            f.write(f"{i} {j} {kn!r} {ks!r} {kr!r}\n")
    friction_angle = math.atan(problem.friction)
    with open(os.path.join(outdir, "bench.py"), "w") as f:
        f.write(f"""# hfdem peer problem in YADE: a monolayer of spheres moving in the x-y plane only.
# Run (in this folder): yade -j T -n -x bench.py
import os
import time

from yade import O, utils
from yade.wrapper import *
from yade.minieigenHP import Vector3

here = os.getcwd()  # yade runs the script with __file__ set to its own launcher
steps = {steps}
young = {problem.young_modulus!r}
mat = O.materials.append(CohFrictMat(young=young, poisson={problem.stiffness_ratio!r},
                                     density={problem.density!r},
                                     frictionAngle={friction_angle!r},
                                     normalCohesion=1e30, shearCohesion=1e30,
                                     momentRotationLaw=True, isCohesive=True))
bodies = []
with open(os.path.join(here, "particles.txt")) as f:
    for line in f:
        x, y, r, m, vx, vy = map(float, line.split())
        b = utils.sphere((x, y, 0.0), r, material=mat)
        b.state.blockedDOFs = 'zXY'
        b.state.mass = m
        b.state.inertia = Vector3(0.5 * m * r * r, 0.5 * m * r * r, 0.5 * m * r * r)
        b.state.vel = Vector3(vx, vy, 0.0)
        bodies.append(b)
O.bodies.append(bodies)

ip2 = Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=True, setCohesionOnNewContacts=False)
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb()], verletDist={0.5 * rmin!r}),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom6D()], [ip2],
                    [Law2_ScGeom6D_CohFrictPhys_CohesionMoment(useIncrementalForm=True)]),
    NewtonIntegrator(damping=0.0, gravity=(0, 0, 0)),
]
O.dt = {problem.time_step!r}

bonds = []
with open(os.path.join(here, "bonds.txt")) as f:
    for line in f:
        i, j, kn, ks, kr = line.split()
        bonds.append((int(i), int(j), float(kn), float(ks), float(kr)))
for i, j, kn, ks, kr in bonds:
    utils.createInteraction(i, j)
O.step()  # setCohesionNow: the existing (bonded) interactions become cohesive
for i, j, kn, ks, kr in bonds:
    phys = O.interactions[i, j].phys
    phys.kn = kn
    phys.ks = ks
    phys.kr = kr

start = time.perf_counter()
O.run(steps, True)
seconds = time.perf_counter() - start
print("PEER_TIMING steps=%d seconds=%.6f" % (steps, seconds), flush=True)
intact = sum(1 for i in O.interactions if i.isReal and not i.phys.cohesionBroken)
print("PEER_INFO bonds=%d intact_bonds=%d" % (len(bonds), intact), flush=True)
""")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("problem")
    parser.add_argument("outdir")
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--lammps-steps", type=int)
    parser.add_argument("--esys-steps", type=int)
    parser.add_argument("--yade-steps", type=int)
    parser.add_argument("--only", nargs="*", default=["lammps", "esys", "yade"])
    args = parser.parse_args()
    problem = Problem(args.problem)
    if "lammps" in args.only:
        write_lammps(problem, os.path.join(args.outdir, "lammps"), args.lammps_steps or args.steps)
    if "esys" in args.only:
        write_esys(problem, os.path.join(args.outdir, "esys"), args.esys_steps or args.steps)
    if "yade" in args.only:
        write_yade(problem, os.path.join(args.outdir, "yade"), args.yade_steps or args.steps)


if __name__ == "__main__":
    main()
