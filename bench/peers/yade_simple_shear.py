# -*- coding: utf-8 -*-
"""Benchmark peer: vsl's drained simple shear (the `simple_shear` program preset) in YADE, driven
by Peri3dController, on the same packing.

Run (Debian yade 2023.02a):
    yade -n -x -j 1 yade_simple_shear.py PACKING OUT.csv [--p0 PA] [--inertial-number I | --rate R]
                                         [--gamma G] [--dt S] [--mu-law eq4|constant] [--mu MU]
                                         [--mu-every K] [--mod M] [--pure-shear] [--every K]

Scene: yade_scene.load_table1_packing (the Table 1 springs of Eqs. 1, 2, 7 and 9, the rolling cap
of Eq. 8, no twisting resistance), Coulomb with Eq. 4's mu (default; yade_scene.friction_eq4 every
--mu-every steps, a new contact at mu_max) or a constant --mu, density 2650, Cundall damping 0.2,
leapfrog with the spheres' own moments of inertia (vsl runs with rotational_inertia_scale 1).

1. Consolidation to p0 isotropically, as yade_cyclic.py: PeriTriaxController at the reference
   rate, each axis within 1 % of p0, unbalanced force below 0.01 (vsl's consolidation of an
   imported packing, its equilibrium defaults).
2. Simple shear with x the vertical axis and the shear in the x-y plane, vsl's "12" component:
   Peri3dController with
     * xx: stress-controlled, held at the vertical stress reached by the consolidation (vsl's
       preset: `"11": {"hold": true}`), Peri3dController's own predictor (gain --mod, 0.1);
     * yy, zz: strain-controlled at 0 (vsl: `"22"`, `"33"` at rate 0): the two other normal
       STRAINS are held, not their stresses, in both codes;
     * yz, zx: strain 0; xy: the engineering shear strain at the constant rate R (vsl: `"12"` at
       rate 1 x the reference rate), to --gamma.
   Peri3dController imposes a symmetric strain rate (a pure shear, the cell does not rotate).
   vsl's "12" moves L_21 alone (v_y grows with x: a simple shear, which also spins at gamma_dot/2).
   So that both codes deform the cell alike, a PyRunner after the controller adds that spin,
   W = L_vsl - L_pure, to O.cell.velGrad every step; --pure-shear leaves it out (Peri3dController
   as it is) to show how much the spin matters.
   Sign: compression-positive in the output, as vsl: vsl's gamma12 > 0 is L_21 < 0 in the
   tension-positive velocity gradient, so YADE's xy strain goal is negative; tau = -sigma_xy.
   The reference rate from the inertial number as vsl's reference_rate (jobs/job_context.cpp):
   rate = I sqrt(p0 / rho) / d_mean, d_mean the number mean diameter, rho without density scaling.
Writes OUT.csv: gamma12, tau_kPa, sv_kPa (s11), s22_kPa, s33_kPa, eps_v, time_s every --every
steps of the shear, then a "# RESULT ..." line; the last line of stdout is the same
RESULT code=yade ... steps=... seconds=... dt=... tau_peak_kPa=... gamma_peak=...
(seconds: the shear only; consolidation_s apart).
"""
import argparse
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import peerlib as pl  # noqa: E402
from yade_scene import contact_engines, friction_eq4, load_table1_packing  # noqa: E402

from yade import *  # noqa: F401,F403,E402
from yade import utils  # noqa: E402

ap = argparse.ArgumentParser(prog='yade_simple_shear.py')
ap.add_argument('packing')
ap.add_argument('out')
ap.add_argument('--p0', type=float, default=300e3, help='Pa, the isotropic consolidation')
ap.add_argument('--inertial-number', type=float, default=1e-3)
ap.add_argument('--rate', type=float, default=0.0, help='1/s; overrides --inertial-number')
ap.add_argument('--gamma', type=float, default=0.1, help='the shear strain at the end')
ap.add_argument('--dt', type=float, default=0.0, help='s; default 0.5 * PWaveTimeStep()')
ap.add_argument('--mu-law', choices=['constant', 'eq4'], default='eq4')
ap.add_argument('--mu', type=float, default=pl.MU, help='constant mu (--mu-law constant)')
ap.add_argument('--mu-every', type=int, default=10)
ap.add_argument('--mod', type=float, default=0.1, help='Peri3dController.mod (its default)')
ap.add_argument('--pure-shear', action='store_true',
                help="Peri3dController's symmetric strain rate alone, no spin")
ap.add_argument('--every', type=int, default=20, help='steps between rows of OUT.csv')
ap.add_argument('--grow', type=float, default=0.25, help='PeriTriaxController.growDamping')
args = ap.parse_args(sys.argv[1:])

# With Eq. 4 a contact is born at mu_max (nil normal stress), so that is the material's value.
H, spheres = load_table1_packing(args.packing, pl.MU_MAX if args.mu_law == 'eq4' else args.mu)
rmin = min(s[3] for s in spheres)
d_mean = 2 * sum(s[3] for s in spheres) / len(spheres)
p0 = args.p0
rate = args.rate if args.rate > 0 else args.inertial_number * math.sqrt(p0 / pl.DENSITY) / d_mean
radius = [b.shape.radius for b in O.bodies]


def eq4():
    friction_eq4(radius)


friction = [PyRunner(iterPeriod=args.mu_every, command='eq4()')] if args.mu_law == 'eq4' else []
triax = PeriTriaxController(goal=(-p0, -p0, -p0), stressMask=0b111,
                            maxStrainRate=(rate, rate, rate), maxUnbalanced=0.01,
                            relStressTol=0.01, growDamping=args.grow, globUpdate=1,
                            doneHook='O.pause()', label='triax')
contact = contact_engines(rmin)
newton = NewtonIntegrator(damping=pl.LOCAL_DAMPING)
O.engines = contact + friction + [triax, newton]
O.dt = args.dt if args.dt > 0 else 0.5 * utils.PWaveTimeStep()

t_start = time.time()
O.run()
O.wait()
t_cons = time.time() - t_start
n_solid = sum(4.0 / 3.0 * math.pi * r ** 3 for (_, _, _, r) in spheres)
n_cons = 1 - n_solid / O.cell.volume
s = utils.getStress()
sv0 = -s[0, 0]
print('consolidated to p0 in %d steps, %.1f s; s11 %.2f s22 %.2f s33 %.2f kPa, unbalanced %.4f, '
      'n %.4f; dt %.4e s; rate %.4g 1/s'
      % (O.iter, t_cons, sv0 / 1e3, -s[1, 1] / 1e3, -s[2, 2] / 1e3, utils.unbalancedForce(),
         n_cons, O.dt, rate))
sys.stdout.flush()

# the goal a little beyond --gamma: the run stops at --gamma before the controller's progress
# reaches 1 (its doneHook), so every step is at the constant rate
gamma_goal = 1.02 * args.gamma
zero = [(0, 0), (1, 0)]
p3d = Peri3dController(goal=(-sv0, 0, 0, 0, 0, -gamma_goal), stressMask=0b000001,
                       nSteps=int(round(gamma_goal / (rate * O.dt))), maxStrainRate=50 * rate,
                       mod=args.mod, xxPath=[(0, 1), (1, 1)], yyPath=zero, zzPath=zero,
                       yzPath=zero, zxPath=zero, xyPath=[(0, 0), (1, 1)], label='p3d')
# the held stress's "ideal" value is the one it starts at (Peri3dController starts it at 0)
p3d.stressIdeal = Vector6(-sv0, 0, 0, 0, 0, 0)
v0 = O.cell.volume
st = {'it0': O.iter, 't0': O.time, 'rows': [], 'max_err': 0.0, 'done': False}


def row():
    s = utils.getStress()
    tau = -0.5 * (s[0, 1] + s[1, 0])
    return (-p3d.strain[5], tau / 1e3, -s[0, 0] / 1e3, -s[1, 1] / 1e3, -s[2, 2] / 1e3,
            -math.log(O.cell.volume / v0), O.time - st['t0'])


def step():
    """Once a step, after Peri3dController set velGrad and before NewtonIntegrator moves the
    cell: vsl's spin, the rows, the end."""
    if not args.pure_shear:
        g = p3d.strainRate[5]  # engineering xy strain rate, tension-positive
        L = O.cell.velGrad
        L[1, 0] += 0.5 * g
        L[0, 1] -= 0.5 * g
        O.cell.velGrad = L
    k = O.iter - st['it0']
    if k % args.every == 0:
        r = row()
        st['rows'].append(r)
        st['max_err'] = max(st['max_err'], abs(r[2] * 1e3 - sv0) / sv0)
    if -p3d.strain[5] >= args.gamma:
        st['done'] = True
        O.pause()


O.engines = contact + friction + [p3d, PyRunner(iterPeriod=1, command='step()'), newton]
t1 = time.time()
O.run()
O.wait()
wall = time.time() - t1
st['rows'].append(row())
steps = O.iter - st['it0']
peak = max(st['rows'], key=lambda r: r[1])
result = ('RESULT code=yade mu_law=%s spin=%s particles=%d steps=%d seconds=%.4g '
          'consolidation_s=%.4g consolidation_steps=%d dt=%.4e rate=%.5g sv0_kPa=%.6g n0=%.5f '
          'tau_peak_kPa=%.6g gamma_peak=%.5g max_sv_error=%.3e'
          % (args.mu_law, 'no' if args.pure_shear else 'yes', len(spheres), steps, wall, t_cons,
             st['it0'], O.dt, rate, sv0 / 1e3, n_cons, peak[1], peak[0], st['max_err']))
with open(args.out, 'w') as f:
    f.write('gamma12,tau_kPa,sv_kPa,s22_kPa,s33_kPa,eps_v,time_s\n')
    for r in st['rows']:
        f.write('%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n' % r)
    f.write('# %s\n' % result)
sys.stdout.write(result + '\n')
sys.stdout.flush()
