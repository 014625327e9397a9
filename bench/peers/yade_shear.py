# -*- coding: utf-8 -*-
"""Benchmark peer: the engine's shear scene timed in YADE.

Run (Debian yade 2023.02a; threads are a yade option, not a script option):
    yade -n -x -j THREADS yade_shear.py PACKING [STEPS] [--dt DT] [--rate R] [--mu MU]
or via the wrapper:
    bash yade_shear.sh PACKING [STEPS] [THREADS] [DT]

Scene: the periodic packing from PACKING (engine text format, see peerlib.py),
CohFrictMat + Ip2_CohFrictMat_CohFrictMat_CohFrictPhys +
Law2_ScGeom6D_CohFrictPhys_CohesionMoment (incremental form), i.e.
  kn = 2 E R1 R2/(R1+R2)            with E = Ec = 500 MPa  -> kn = Ec*Rmean (exact)
  ks = kn * poisson                 with poisson = alpha_t = 0.3 (exact)
  |Fs| <= tan(frictionAngle) Fn     with tan(frictionAngle) = mu = 0.5
  kr = ks * alphaKr * R1 * R2       with alphaKr = alpha_r = 5 (exact)
  |Mr| <= min(etaRoll R1, etaRoll R2) |Fn|, etaRoll = eta_r = 0.25 (exact)
  ktw = 0 (alphaKtw = 0): no twisting resistance
no cohesion, NewtonIntegrator(damping=0.2) (Cundall local damping), density
2650, cell compressed along z at constant true strain rate (velGrad_zz = -rate)
with x, y fixed.  Fixed O.dt (default 0.5*sqrt(m_min/kn_max), printed).
One untimed warm-up step (initial collision detection, contact creation), then
O.run(STEPS, True) is timed with time.time().  Last line:
RESULT code=yade threads=... particles=... steps=... seconds=... particle_steps_per_s=...
"""
import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import peerlib as pl  # noqa: E402
from yade_scene import contact_engines, load_table1_packing  # noqa: E402

from yade import *  # noqa: F401,F403,E402
from yade import utils  # noqa: E402
import yade.config  # noqa: E402

ap = argparse.ArgumentParser(prog='yade_shear.py')
ap.add_argument('packing')
ap.add_argument('steps', nargs='?', type=int, default=2000)
ap.add_argument('--dt', type=float, default=0.0, help='fixed time step [s] (default: 0.5*sqrt(m_min/kn_max))')
ap.add_argument('--rate', type=float, default=pl.STRAIN_RATE, help='axial compression strain rate [1/s]')
ap.add_argument('--mu', type=float, default=pl.MU)
ap.add_argument('--verlet', type=float, default=0.5,
                help='InsertionSortCollider.verletDist as a fraction of the smallest radius')
args = ap.parse_args(sys.argv[1:])

t_load = time.time()
H, spheres = load_table1_packing(args.packing, args.mu)
dt = args.dt if args.dt > 0 else pl.default_dt(spheres)
rmin = min(s[3] for s in spheres)

O.engines = contact_engines(rmin, args.verlet) + [
    NewtonIntegrator(damping=pl.LOCAL_DAMPING, label='newton'),
]
O.dt = dt
O.cell.velGrad = Matrix3(0, 0, 0, 0, 0, 0, 0, 0, -args.rate)


def state(tag):
    s = utils.getStress()
    p = -(s[0, 0] + s[1, 1] + s[2, 2]) / 3.0
    print('%s: iter=%d mean_stress=%.5g Pa  sxx=%.5g syy=%.5g szz=%.5g (compression>0)  '
          'unbalanced=%.3g  contacts=%d  Lz=%.6g'
          % (tag, O.iter, p, -s[0, 0], -s[1, 1], -s[2, 2], utils.unbalancedForce(),
             sum(1 for i in O.interactions if i.isReal), O.cell.hSize[2, 2]))
    sys.stdout.flush()
    return p


print('yade %s  threads=%d  %s' % (yade.config.version, O.numThreads, pl.summary(H, spheres)))
print('dt=%.6e s (%s)  strain_rate_zz=%.4g 1/s  mu=%g  verletDist=%.4g m  steps=%d'
      % (dt, 'given' if args.dt > 0 else 'default 0.5*sqrt(m_min/kn_max)', -args.rate, args.mu,
         args.verlet * rmin, args.steps))

O.run(1, True)  # warm-up, untimed: first collider run + creation of all contacts
print('setup (load + warm-up step) %.2f s' % (time.time() - t_load))
p0 = state('start')

# check the stiffness mapping on one contact
for i in O.interactions:
    if i.isReal:
        r1, r2 = O.bodies[i.id1].shape.radius, O.bodies[i.id2].shape.radius
        kn = pl.kn_pair(r1, r2)
        kt = pl.ALPHA_T * kn
        print('check contact %d-%d: kn=%.5g (model %.5g) ks=%.5g (model %.5g) kr=%.5g (model %.5g) '
              'maxRollPl=%.4g (model %.4g) tan(phi)=%.4g'
              % (i.id1, i.id2, i.phys.kn, kn, i.phys.ks, kt, i.phys.kr, pl.ALPHA_R * r1 * r2 * kt,
                 i.phys.maxRollPl, pl.ETA_R * min(r1, r2), i.phys.tangensOfFrictionAngle))
        break

ncoll0 = collider.numAction
c0 = os.times()
t0 = time.time()
O.run(args.steps, True)
t1 = time.time()
c1 = os.times()
cpu = (c1.user - c0.user) + (c1.system - c0.system)
# < 100 % means the threads did not get their cores (shared machine): timing is contaminated
print('cpu use during the timed steps: %.0f%% of %d thread(s) (process cpu %.2f s / wall %.2f s)'
      % (100.0 * cpu / (t1 - t0) / O.numThreads, O.numThreads, cpu, t1 - t0))
print('collider (neighbour search) runs during the timed steps: %d' % (collider.numAction - ncoll0))

p1 = state('end')
nroll = sum(1 for i in O.interactions if i.isReal and i.phys.moment_bending.norm() > 0)
ncap = sum(1 for i in O.interactions if i.isReal and i.phys.moment_bending.norm()
           >= 0.999 * i.phys.maxRollPl * i.phys.normalForce.norm() > 0)
print('rolling moments: %d contacts with nonzero moment, %d at the plastic cap' % (nroll, ncap))
if not (1e4 < p1 < 1e7):
    print('WARNING: mean stress %.4g Pa is far from the ~300 kPa expected (units/packing?)' % p1)
# one write() so that yade's own stderr messages cannot split the line
sys.stdout.write(pl.result_line('yade', O.numThreads, len(spheres), args.steps, t1 - t0) + '\n')
sys.stdout.flush()
