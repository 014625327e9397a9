# -*- coding: utf-8 -*-
"""Benchmark peer: vsl's cyclic undrained (isochoric) test in YADE, on the same packing.

Run (Debian yade 2023.02a):
    yade -n -x -j 1 yade_cyclic.py PACKING OUT.csv [--p0 PA] [--csr R | --q-cyc PA]
                                   [--inertial-number I | --rate R] [--dt S] [--mu MU]
                                   [--mu-law constant|eq4] [--max-cycles N] [--p-ratio F]
                                   [--every K]

Scene: yade_scene.load_table1_packing (CohFrictMat + Law2_ScGeom6D_CohFrictPhys_CohesionMoment:
the springs of Eqs. 1, 2, 7 with Table 1's Eq. 9 stiffnesses, the rolling cap of Eq. 8, no
twisting resistance; Coulomb (Eq. 3) at a constant mu, or with --mu-law eq4 at Eq. 4's mu),
density 2650, Cundall damping 0.2, as yade_drained.py. The packing is first brought to p0
isotropically (PeriTriaxController at the reference rate, each axis within 1 % of p0, unbalanced
force below 0.01), as vsl consolidates an imported packing.

Then the paper's alternating undrained cyclic loading (section 6.3), driven as vsl's
cyclic_undrained path (jobs/paths/cyclic.cpp) drives its cell, step for step:
  * isochoric: eps2 = eps3 = -eps1/2 (section 6.3); the lateral rates follow the axial one;
  * x is the axial axis, as in vsl's element tests;
  * q = s1 - (s2 + s3)/2 is servo-controlled on a target that ramps at q_rate = q_cyc * rate /
    0.002 (the time vsl's reference rate takes for 0.2 % of strain) toward +q_cyc, holds there
    until q reaches 0.999 q_cyc, then ramps from the q reached toward -q_cyc, and so on. The axial
    rate is not constant: it is what the servo needs (capped at 50 x the reference rate);
  * the servo is vsl's CellController (engine/controller.cpp) for this one stress axis:
        rate1 = clamp((gain (err + 0.01 sum err) / dt + q_rate) / S, -50 rate, 50 rate),
    err = target - q, the integral restarted with each new target (each reversal, each held
    chunk), gain 0.05, S = e.C.e the affine stiffness of the isochoric mode e = (1, -1/2, -1/2)
    refreshed every 10 steps; YADE's getStressAndTangent gives that same C (Kruyt and
    Rothenburg: C_ab = 1/V sum l^2 [(kn - kt) n_a^2 n_b^2 + kt delta_ab n_a^2], vsl's
    Scene::affine_stiffness);
  * vsl checks its path between chunks of at most 50 steps, shortened so that a ramping target
    lands on +-q_cyc, and of 5 steps while the target holds; reversals, cycle rows and the end
    are decided there. This script keeps the same chunks, so a reversal comes as late as in vsl;
  * cycles: each reversal is a half cycle, N = half cycles / 2 (a reversal at +q_cyc ends
    N = 0.5, the next at -q_cyc ends cycle 1); a row of OUT.cycles.csv per full cycle (p at the
    reversal from extension, p_min over the cycle), as vsl's "cycles" series;
  * liquefaction, checked at the end of each chunk: p' < p_ratio p0 (vsl's
    liquefaction_p_ratio, 0.05), or |eps1| > 0.3 (vsl's strain runaway); N_liq = N at that
    chunk. At max_cycles: no liquefaction (N_liq none). vsl's double-amplitude criterion is off
    by default and not done here.
  * the reference rate from the inertial number as vsl's reference_rate (jobs/job_context.cpp):
    rate = I sqrt(p0 / rho) / d_mean, d_mean the number mean diameter, rho without density
    scaling (a test's default); or --rate directly.
YADE moves the cell by a first-order step (hSize += dt L hSize), so the lateral rate is set to
keep det(I + dt L) = 1 exactly (vsl's exp(dt L) keeps the volume to rounding); the volume
change over the test is printed.

Writes OUT.csv: cycle, eps1, q_kPa, p_kPa, time_s every K steps (--every, 20) of the cyclic
phase, with a last comment line "# RESULT ..."; OUT.cycles.csv: one row per full cycle. The
last line of stdout:
RESULT code=yade particles=... N_liq=... criterion=... steps=... seconds=... dt=... rate=...
(seconds: the cyclic phase only; consolidation_s apart).
"""
import argparse
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import peerlib as pl  # noqa: E402
from yade_scene import contact_engines, load_table1_packing  # noqa: E402
from yade_scene import friction_eq4 as scene_friction_eq4  # noqa: E402

from yade import *  # noqa: F401,F403,E402
from yade import utils  # noqa: E402

ap = argparse.ArgumentParser(prog='yade_cyclic.py')
ap.add_argument('packing')
ap.add_argument('out')
ap.add_argument('--p0', type=float, default=300e3, help='Pa')
ap.add_argument('--csr', type=float, default=0.1, help='q_cyc / (2 p0), unless --q-cyc')
ap.add_argument('--q-cyc', type=float, default=0.0, help='Pa')
ap.add_argument('--inertial-number', type=float, default=3e-3)
ap.add_argument('--rate', type=float, default=0.0, help='1/s; overrides --inertial-number')
ap.add_argument('--dt', type=float, default=0.0, help='s; default 0.5 * PWaveTimeStep()')
ap.add_argument('--mu', type=float, default=pl.MU, help='constant mu (--mu-law constant)')
ap.add_argument('--mu-law', choices=['constant', 'eq4'], default='constant',
                help="eq4: the paper's Eq. 4 from each contact's normal stress (Eq. 5), every "
                     "--mu-every steps")
ap.add_argument('--mu-min', type=float, default=pl.MU_MIN)
ap.add_argument('--mu-max', type=float, default=pl.MU_MAX)
ap.add_argument('--sigma-ref', type=float, default=pl.SIGMA_REF,
                help='sigma_c^R of Eq. 4, Pa')
ap.add_argument('--mu-every', type=int, default=10)
ap.add_argument('--max-cycles', type=float, default=100)
ap.add_argument('--p-ratio', type=float, default=0.05)
ap.add_argument('--every', type=int, default=20, help='steps between rows of OUT.csv')
ap.add_argument('--grow', type=float, default=0.25, help='PeriTriaxController.growDamping')
args = ap.parse_args(sys.argv[1:])

# vsl's CellController defaults and chunking (engine/controller.hpp, jobs/job_state.hpp,
# jobs/paths/cyclic.cpp)
GAIN, INTEGRAL_GAIN, STIFFNESS_EVERY = 0.05, 0.01, 10
CHUNK_STEPS, HOLD_STEPS = 50, 5
REVERSAL_FRACTION, RUNAWAY_STRAIN, INSTABILITY_STRAIN = 0.999, 0.3, 0.005
SOFTENING_RATIO = 2.0  # vsl's softening_ratio default (TestSpec, jobs/paths/cyclic.cpp)

# With Eq. 4 a contact is born at mu_max (nil normal stress), so that is the material's value.
H, spheres = load_table1_packing(args.packing, args.mu_max if args.mu_law == 'eq4' else args.mu)
rmin = min(s[3] for s in spheres)
d_mean = 2 * sum(s[3] for s in spheres) / len(spheres)
p0 = args.p0
rate = args.rate if args.rate > 0 else args.inertial_number * math.sqrt(p0 / pl.DENSITY) / d_mean
q_cyc = args.q_cyc if args.q_cyc > 0 else 2 * p0 * args.csr
q_rate = q_cyc * rate / 0.002

radius = [b.shape.radius for b in O.bodies]


def friction_eq4():
    """Eq. 4 (yade_scene.friction_eq4); it lags Fn by at most --mu-every steps."""
    scene_friction_eq4(radius, args.mu_min, args.mu_max, args.sigma_ref)


friction = [PyRunner(iterPeriod=args.mu_every, command='friction_eq4()')] \
    if args.mu_law == 'eq4' else []
triax = PeriTriaxController(goal=(-p0, -p0, -p0), stressMask=0b111,
                            # vsl's isotropic servo moves each axis at most at the reference rate
                            maxStrainRate=(rate, rate, rate), maxUnbalanced=0.01,
                            relStressTol=0.01, growDamping=args.grow, globUpdate=1,
                            doneHook='consolidated()', label='triax')
contact = contact_engines(rmin)
newton = NewtonIntegrator(damping=pl.LOCAL_DAMPING)
O.engines = contact + friction + [triax, newton]
O.dt = args.dt if args.dt > 0 else 0.5 * utils.PWaveTimeStep()


def consolidated():
    O.pause()


def state_after_consolidation():
    """n, 2C/N and Thornton's zm (rattlers: fewer than 2 contacts), as vsl's sample summary."""
    count = [0] * len(O.bodies)
    for i in O.interactions:
        if i.isReal and i.phys.normalForce.norm() > 0:
            count[i.id1] += 1
            count[i.id2] += 1
    n_solid = sum(4.0 / 3.0 * math.pi * r ** 3 for (_, _, _, r) in spheres)
    n0, n1 = count.count(0), count.count(1)
    zm = (sum(count) - n1) / max(len(count) - n0 - n1, 1)
    return 1 - n_solid / O.cell.volume, sum(count) / len(count), zm


t_start = time.time()
O.run()
O.wait()
t_cons = time.time() - t_start
s = utils.getStress()
n_cons, z_cons, zm_cons = state_after_consolidation()
print('consolidated to p0 in %d steps, %.1f s; p %.2f kPa, q %.2f kPa, unbalanced %.4f; '
      'n %.4f, 2C/N %.3f, zm %.3f; dt %.4e s; rate %.4g 1/s; q_cyc %.1f kPa, q_rate %.4g kPa/s'
      % (O.iter, t_cons, -s.trace() / 3e3, (-s[0, 0] + 0.5 * (s[1, 1] + s[2, 2])) / 1e3,
         utils.unbalancedForce(), n_cons, z_cons, zm_cons, O.dt, rate, q_cyc / 1e3, q_rate / 1e3))
sys.stdout.flush()


class Ramp:
    """A target for q: `value` at `t0`, moving at `slope` Pa/s (vsl's AxisControl target)."""

    def __init__(self, value, slope, t0):
        self.value, self.slope, self.t0, self.integral = value, slope, t0, 0.0

    def at(self, t):
        return self.value + self.slope * (t - self.t0)


lx0, v0 = O.cell.hSize[0, 0], O.cell.volume
st = {'dir': 1.0, 'half': 0, 'target': Ramp(0.0, q_rate, O.time), 'stiff': None,
      'stiff_iter': -1, 'chunk_left': CHUNK_STEPS, 'it0': O.iter, 't0': O.time,
      'eps_min': 0.0, 'eps_max': 0.0, 'p_min': p0, 'rows': [], 'cycles': [],
      'N_liq': None, 'criterion': 'none', 'instability': None, 'max_rate': 0.0,
      'da_first': 0.0, 'eps_rev': 0.0, 'softening': None}


def eps1():
    return math.log(lx0 / O.cell.hSize[0, 0])  # log strain, compression positive


def p_q():
    s = utils.getStress()
    sx, sy, sz = -s[0, 0], -s[1, 1], -s[2, 2]
    return (sx + sy + sz) / 3, sx - 0.5 * (sy + sz)


def steps_to_target():
    """vsl's Cyclic::steps_to_target: the steps that bring a ramping target to +-q_cyc."""
    tg = st['target']
    if tg.slope == 0:
        return HOLD_STEPS
    n = math.ceil((st['dir'] * q_cyc - tg.at(O.time)) / (tg.slope * O.dt))
    return int(min(max(n, 1), CHUNK_STEPS))


def end_of_chunk(p, q):
    """vsl's Cyclic::chunk: reversals, cycle rows, the end; then the next chunk's length."""
    d, tg, t = st['dir'], st['target'], O.time
    e1 = eps1()
    if d * tg.at(t) >= q_cyc:
        st['target'] = Ramp(d * q_cyc, 0.0, t)  # hold (a fresh target: integral restarts)
    st['eps_min'], st['eps_max'] = min(st['eps_min'], e1), max(st['eps_max'], e1)
    st['p_min'] = min(st['p_min'], p)
    if d * q >= q_cyc * REVERSAL_FRACTION:
        st['dir'] = -d
        st['half'] += 1
        st['target'] = Ramp(q, -d * q_rate, t)
        st['eps_rev'] = e1
        if d < 0:  # compression then extension: a full cycle
            st['cycles'].append((st['half'] / 2, st['p_min'] / 1e3, p / 1e3, st['eps_min'],
                                 st['eps_max']))
            if st['half'] == 2:
                st['da_first'] = st['eps_max'] - st['eps_min']
            st['p_min'], st['eps_min'], st['eps_max'] = p, e1, e1
    st['chunk_left'] = steps_to_target()
    n = st['half'] / 2
    if st['instability'] is None and abs(e1) > INSTABILITY_STRAIN:
        st['instability'] = (n, p / 1e3, e1)
    # vsl's softening_onset: a half cycle strains the sample SOFTENING_RATIO times the first
    # cycle's double amplitude since its reversal
    if (st['softening'] is None and st['da_first'] > 0
            and abs(e1 - st['eps_rev']) > SOFTENING_RATIO * st['da_first']):
        st['softening'] = (n, p / 1e3, e1)
    if p < args.p_ratio * p0 or abs(e1) > RUNAWAY_STRAIN:
        st['N_liq'] = n
        st['criterion'] = 'p_ratio' if p < args.p_ratio * p0 else 'strain_runaway'
        O.pause()
    elif n >= args.max_cycles:
        O.pause()


def servo():
    """Once a step, before NewtonIntegrator moves the cell: vsl's CellController for q."""
    p, q = p_q()
    if st['chunk_left'] == 0:
        end_of_chunk(p, q)
        if st['N_liq'] is not None or st['half'] / 2 >= args.max_cycles:
            return
    st['chunk_left'] -= 1
    k = O.iter - st['it0']
    if k % args.every == 0:
        st['rows'].append((st['half'] / 2, eps1(), q / 1e3, p / 1e3, O.time - st['t0']))
    if st['stiff'] is None or O.iter - st['stiff_iter'] >= STIFFNESS_EVERY:
        C = utils.getStressAndTangent(symmetry=True)[1]  # 6x6 Voigt, xx yy zz first
        e = (1.0, -0.5, -0.5)
        st['stiff'] = sum(e[a] * C[a, b] * e[b] for a in range(3) for b in range(3))
        st['stiff_iter'] = O.iter
    tg = st['target']
    err = tg.at(O.time) - q
    tg.integral += err
    r = (GAIN * (err + INTEGRAL_GAIN * tg.integral) / O.dt + tg.slope) / st['stiff'] \
        if st['stiff'] > 0 else math.copysign(50 * rate, err)
    r = min(max(r, -50 * rate), 50 * rate)  # compression-positive axial rate
    st['max_rate'] = max(st['max_rate'], abs(r))
    a = r * O.dt
    lateral = (1.0 / math.sqrt(1.0 - a) - 1.0) / O.dt  # (1 - a)(1 + b)^2 = 1: isochoric step
    O.cell.velGrad = Matrix3(-r, 0, 0, 0, lateral, 0, 0, 0, lateral)


O.engines = contact + friction + [PyRunner(iterPeriod=1, command='servo()'), newton]
O.cell.velGrad = Matrix3.Zero
t1 = time.time()
O.run()
O.wait()
wall = time.time() - t1
steps = O.iter - st['it0']
p_end, q_end = p_q()
st['rows'].append((st['half'] / 2, eps1(), q_end / 1e3, p_end / 1e3, O.time - st['t0']))
n_liq = 'none' if st['N_liq'] is None else '%g' % st['N_liq']
result = ('RESULT code=yade mu_law=%s particles=%d N_liq=%s criterion=%s cycles_run=%g '
          'steps=%d seconds=%.4g consolidation_s=%.4g dt=%.4e rate=%.5g q_cyc_kPa=%.6g '
          'p0_kPa=%.6g n0=%.5f z0=%.4f zm0=%.4f volume_change=%.2e max_axial_rate=%.4g '
          'softening_p_kPa=%s'
          % (args.mu_law, len(spheres), n_liq, st['criterion'], st['half'] / 2, steps, wall,
             t_cons, O.dt, rate, q_cyc / 1e3, p0 / 1e3, n_cons, z_cons, zm_cons,
             O.cell.volume / v0 - 1, st['max_rate'],
             'none' if st['softening'] is None else '%.4g' % st['softening'][1]))
with open(args.out, 'w') as f:
    f.write('cycle,eps1,q_kPa,p_kPa,time_s\n')
    for row in st['rows']:
        f.write('%g,%.6g,%.6g,%.6g,%.6g\n' % row)
    f.write('# %s\n' % result)
with open(os.path.splitext(args.out)[0] + '.cycles.csv', 'w') as f:
    f.write('cycle,p_min_kPa,p_end_kPa,eps1_min,eps1_max\n')
    for row in st['cycles']:
        f.write('%g,%.6g,%.6g,%.6g,%.6g\n' % row)
if st['instability']:
    print('instability (|eps1| > 0.5 %%): cycle %g, p %.1f kPa, eps1 %.4f' % st['instability'])
sys.stdout.write(result + '\n')
sys.stdout.flush()
