# -*- coding: utf-8 -*-
"""Benchmark peer: the drained triaxial test of bench/time_to_solution.sh in YADE.

Run (Debian yade 2023.02a):
    yade -n -x -j 1 yade_drained.py PACKING OUT.csv [--p0 PA] [--rate R] [--eps1 E] [--mu MU]
                                    [--dt-rule pwave|gsts]

The same law as yade_shear.py (CohFrictMat, Law2_ScGeom6D_CohFrictPhys_CohesionMoment: the Table 1
springs, Coulomb with constant mu, rolling resistance), density 2650, Cundall damping 0.2. The
packing is first brought to p0 isotropically (PeriTriaxController, stress on all three axes,
until the stress is within 1 % and the unbalanced force below 0.01); then the x axis is
compressed at a constant true strain rate while y and z are held at p0 (stressMask 0b110), to
eps1 = ln(Lx0 / Lx) = E. The x axis because vsl's element tests load along x: a packing of a
few thousand spheres is not isotropic, and vsl gives q_peak 1747 kPa on dense2k along x but
1880 kPa along z (YADE 1896 kPa along z), so the two codes must load the same axis.
dt: 0.5 * PWaveTimeStep() (the usual choice), or GlobalStiffnessTimeStepper
(timeStepUpdateInterval 100, defaultDt the same).
Writes OUT.csv: eps1, q_kPa, p_kPa, eps_v, s3_kPa (the lateral stress) every 0.1 % of eps1; last line of stdout:
RESULT code=yade ... steps=... seconds=... q_peak_kPa=...
"""
import argparse
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import peerlib as pl  # noqa: E402
from yade_scene import contact_engines, load_table1_packing  # noqa: E402

from yade import *  # noqa: F401,F403,E402
from yade import utils  # noqa: E402

ap = argparse.ArgumentParser(prog='yade_drained.py')
ap.add_argument('packing')
ap.add_argument('out')
ap.add_argument('--p0', type=float, default=300e3)
ap.add_argument('--rate', type=float, default=30.0)
ap.add_argument('--eps1', type=float, default=0.1)
ap.add_argument('--mu', type=float, default=pl.MU)
ap.add_argument('--dt-rule', choices=['pwave', 'gsts'], default='pwave')
ap.add_argument('--grow', type=float, default=0.25,
                help='PeriTriaxController.growDamping (YADE default 0.25; 1 diverges)')
args = ap.parse_args(sys.argv[1:])
GROW = args.grow

H, spheres = load_table1_packing(args.packing, args.mu)
rmin = min(s[3] for s in spheres)

triax = PeriTriaxController(goal=(-args.p0, -args.p0, -args.p0), stressMask=0b111,
                            # the lateral axes may move ten times as fast as the axial one: a
                            # dilating sample needs more than the axial rate (at 1x the lateral
                            # stress rose from 300 to 580 kPa after the peak)
                            maxStrainRate=(args.rate, 10 * args.rate, 10 * args.rate),
                            maxUnbalanced=0.01,
                            relStressTol=0.01, growDamping=GROW,
                            # the stiffness every step: at the default 5 the lateral stress
                            # lagged by 15 % at 30 /s; at 1 it stays within 0.4 %
                            globUpdate=1,
                            doneHook='consolidated()', label='triax')
engines = contact_engines(rmin) + [triax, NewtonIntegrator(damping=pl.LOCAL_DAMPING)]
O.dt = 0.5 * utils.PWaveTimeStep()
if args.dt_rule == 'gsts':
    engines.insert(3, GlobalStiffnessTimeStepper(timeStepUpdateInterval=100, defaultDt=O.dt))
O.engines = engines

state = {'phase': 'consolidate', 'lx0': 0.0, 'v0': 0.0, 'next': 0.0, 'rows': [], 'it0': 0}


def stresses():
    s = utils.getStress()
    return -s[0, 0], -s[1, 1], -s[2, 2]


def consolidated():
    state['phase'] = 'shear'
    state['lx0'] = O.cell.hSize[0, 0]
    state['v0'] = O.cell.volume
    state['it0'] = O.iter
    triax.stressMask = 0b110
    triax.goal = (-1.0, -args.p0, -args.p0)  # x is driven at maxStrainRate; the run stops at E
    triax.doneHook = ''
    O.pause()


t0 = time.time()
O.run()
O.wait()
t_cons = time.time() - t0
print('consolidated to p0 in %d steps, %.1f s; dt %.4e s' % (O.iter, t_cons, O.dt))

O.engines = O.engines + [PyRunner(iterPeriod=20, command='record()')]


def record():
    eps1 = math.log(state['lx0'] / O.cell.hSize[0, 0])
    if eps1 >= state['next']:
        sx, sy, sz = stresses()
        state['rows'].append((eps1, (sx - 0.5 * (sy + sz)) / 1e3, (sx + sy + sz) / 3e3,
                              -math.log(O.cell.volume / state['v0']), 0.5 * (sy + sz) / 1e3))
        state['next'] += 0.001
    if eps1 >= args.eps1:
        O.pause()


t1 = time.time()
O.run()
O.wait()
wall = time.time() - t1
steps = O.iter - state['it0']
with open(args.out, 'w') as f:
    f.write('eps1,q_kPa,p_kPa,eps_v,s3_kPa\n')
    for r in state['rows']:
        f.write('%.6g,%.6g,%.6g,%.6g,%.6g\n' % r)
q_peak = max(r[1] for r in state['rows'])
sys.stdout.write('RESULT code=yade dt_rule=%s particles=%d steps=%d seconds=%.4g dt=%.4e '
                 'q_peak_kPa=%.6g\n' % (args.dt_rule, len(spheres), steps, wall, O.dt, q_peak))
sys.stdout.flush()
