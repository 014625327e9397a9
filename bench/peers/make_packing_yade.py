# -*- coding: utf-8 -*-
"""Generate a dense periodic sphere packing at ~300 kPa with YADE and write it
in the engine's packing text format (see peerlib.py).

Run (Debian yade 2023.02a):
    yade -n -x -j THREADS make_packing_yade.py OUT.txt [N] [--seed S] [--p 3e5]

Procedure
  1. N radii drawn from a Hostun-RF-like grading (by mass): diameters
     0.125-0.63 mm, D50 = 0.35 mm, Cu = D60/D10 = 1.8 (piecewise log-linear
     passing curve through (0.125,0) (0.2144,10%) (0.35,50%) (0.3859,60%)
     (0.63,100%), i.e. the log-normal with sigma_ln = 0.383 at 10/50/60 %).
  2. Random non-overlapping placement in a cubic periodic cell at solid
     fraction 0.33 (random sequential addition, largest first).
  3. Isotropic compaction with PeriTriaxController (dynCell), fast (max strain
     rate 200/s) to 10 % of the target, then (20/s) to the target mean stress,
     with friction mu = 0 (dense state); same contact law as the
     benchmark otherwise (CohFrictMat, kn = Ec*Rmean, kt = 0.3 kn, rolling
     kr = 5 R1 R2 kt, eta_r = 0.25), Cundall damping 0.2, density 2650.
  4. Friction switched on (mu = 0.5, also on existing contacts) and the
     packing re-stabilised at the target stress.
  5. Cell + wrapped positions written out.
"""
import argparse
import math
import os
import random
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import peerlib as pl  # noqa: E402
from yade_scene import contact_engines  # noqa: E402

from yade import *  # noqa: F401,F403,E402
from yade import utils  # noqa: E402
import yade.config  # noqa: E402

ap = argparse.ArgumentParser(prog='make_packing_yade.py')
ap.add_argument('out')
ap.add_argument('n', nargs='?', type=int, default=10000)
ap.add_argument('--seed', type=int, default=1)
ap.add_argument('--p', type=float, default=3e5, help='target mean stress [Pa]')
ap.add_argument('--mu', type=float, default=pl.MU, help='friction after compaction')
ap.add_argument('--phi0', type=float, default=0.33, help='initial solid fraction')
ap.add_argument('--unbal1', type=float, default=0.01,
                help='unbalanced-force tolerance of the frictionless stage (0.05 is enough for big N)')
ap.add_argument('--unbal2', type=float, default=0.005, help='unbalanced-force tolerance with friction on')
ap.add_argument('--max-iter', type=int, default=400000)
args = ap.parse_args(sys.argv[1:])

# --------------------------------------------------------------------------
# 1. grading
# --------------------------------------------------------------------------
PSD_D = [0.125e-3, 0.2144e-3, 0.35e-3, 0.3859e-3, 0.63e-3]   # diameters [m]
PSD_P = [0.0, 0.10, 0.50, 0.60, 1.0]                         # mass passing


def mass_cdf(d):
    if d <= PSD_D[0]:
        return 0.0
    if d >= PSD_D[-1]:
        return 1.0
    for k in range(len(PSD_D) - 1):
        if d <= PSD_D[k + 1]:
            t = math.log(d / PSD_D[k]) / math.log(PSD_D[k + 1] / PSD_D[k])
            return PSD_P[k] + t * (PSD_P[k + 1] - PSD_P[k])
    return 1.0


rng = random.Random(args.seed)
NB = 4000
edges = [PSD_D[0] * (PSD_D[-1] / PSD_D[0]) ** (k / NB) for k in range(NB + 1)]
num_w = []
for k in range(NB):
    dm = mass_cdf(edges[k + 1]) - mass_cdf(edges[k])
    dc = math.sqrt(edges[k] * edges[k + 1])
    num_w.append(dm / dc ** 3)
tot = sum(num_w)
cum = []
acc = 0.0
for w in num_w:
    acc += w / tot
    cum.append(acc)


def draw_diameter():
    u = rng.random()
    lo, hi = 0, NB - 1
    while lo < hi:
        mid = (lo + hi) // 2
        if cum[mid] < u:
            lo = mid + 1
        else:
            hi = mid
    # uniform in log inside the bin
    return edges[lo] * (edges[lo + 1] / edges[lo]) ** rng.random()


radii = sorted((0.5 * draw_diameter() for _ in range(args.n)), reverse=True)


def mass_quantile(rs, q):
    ds = sorted(2 * r for r in rs)
    ms = [d ** 3 for d in ds]
    tm = sum(ms)
    a = 0.0
    for d, m in zip(ds, ms):
        a += m
        if a >= q * tm:
            return d
    return ds[-1]


D10, D50, D60 = (mass_quantile(radii, q) for q in (0.10, 0.50, 0.60))
print('PSD sample: n=%d dmin=%.4g mm dmax=%.4g mm D10=%.4g D50=%.4g D60=%.4g mm Cu=%.3f'
      % (len(radii), 2e3 * min(radii), 2e3 * max(radii), D10 * 1e3, D50 * 1e3, D60 * 1e3, D60 / D10))

# --------------------------------------------------------------------------
# 2. random sequential addition in a periodic cube
# --------------------------------------------------------------------------
vs = sum(4.0 / 3.0 * math.pi * r ** 3 for r in radii)
L = (vs / args.phi0) ** (1.0 / 3.0)
rmax = radii[0]
ncell = max(1, int(L / (2 * rmax)))
cs = L / ncell
grid = {}
placed = []
for r in radii:
    for attempt in range(200000):
        p = (rng.random() * L, rng.random() * L, rng.random() * L)
        ci = [int(p[k] / cs) % ncell for k in range(3)]
        ok = True
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    key = ((ci[0] + dx) % ncell, (ci[1] + dy) % ncell, (ci[2] + dz) % ncell)
                    for j in grid.get(key, ()):
                        q, rq = placed[j]
                        d2 = 0.0
                        for k in range(3):
                            dd = p[k] - q[k]
                            dd -= L * round(dd / L)
                            d2 += dd * dd
                        if d2 < (r + rq) ** 2:
                            ok = False
                            break
                    if not ok:
                        break
                if not ok:
                    break
            if not ok:
                break
        if ok:
            grid.setdefault(tuple(ci), []).append(len(placed))
            placed.append((p, r))
            break
    else:
        raise RuntimeError('could not place sphere; lower --phi0')
print('placed %d spheres in a periodic cube L=%.5g m (solid fraction %.3f)' % (len(placed), L, args.phi0))

# --------------------------------------------------------------------------
# 3. YADE scene
# --------------------------------------------------------------------------
O.periodic = True
O.cell.hSize = Matrix3(L, 0, 0, 0, L, 0, 0, 0, L)
mat = O.materials.append(CohFrictMat(
    young=pl.EC, poisson=pl.ALPHA_T, frictionAngle=0.0, density=pl.DENSITY,
    isCohesive=False, normalCohesion=0, shearCohesion=0,
    momentRotationLaw=True, alphaKr=pl.ALPHA_R, alphaKtw=0.0, etaRoll=pl.ETA_R, etaTwist=-1,
    label='grain'))
for (p, r) in placed:
    O.bodies.append(utils.sphere(Vector3(*p), r, material=mat))

rmin = min(radii)
O.engines = contact_engines(rmin) + [
    PeriTriaxController(label='triax', dynCell=True, goal=(-0.1 * args.p,) * 3, stressMask=7,
                        maxStrainRate=(200., 200., 200.), maxUnbalanced=0.5, relStressTol=0.05,
                        globUpdate=5, doneHook='phaseDone()'),
    NewtonIntegrator(damping=pl.LOCAL_DAMPING, label='newton'),
    PyRunner(iterPeriod=2000, command='report()'),
]
O.dt = pl.default_dt([(0, 0, 0, r) for r in radii])
print('dt = %.4e s' % O.dt)

phase = [0]
t_start = time.time()


def mean_stress():
    s = utils.getStress()
    return -(s[0, 0] + s[1, 1] + s[2, 2]) / 3.0, s


def porosity():
    return 1.0 - sum(4.0 / 3.0 * math.pi * b.shape.radius ** 3 for b in O.bodies) / O.cell.volume


def report():
    p, s = mean_stress()
    print('iter %7d phase %d  p=%.4g Pa  (%.4g %.4g %.4g)  unbal=%.3g  n=%.4f  Z=%.3f  %.0fs'
          % (O.iter, phase[0], p, -s[0, 0], -s[1, 1], -s[2, 2], utils.unbalancedForce(), porosity(),
             utils.avgNumInteractions(), time.time() - t_start))
    sys.stdout.flush()
    if O.iter > args.max_iter:
        print('max iterations reached, writing current state anyway')
        finish()


def phaseDone():
    if phase[0] == 0:
        report()
        print('fast loose compaction done; now to the target stress (frictionless)')
        phase[0] = 1
        triax.goal = (-args.p,) * 3
        triax.maxStrainRate = (20., 20., 20.)
        triax.maxUnbalanced = args.unbal1
        triax.relStressTol = 2e-3
    elif phase[0] == 1:
        report()
        print('frictionless compaction done; switching friction on (mu=%g)' % args.mu)
        phase[0] = 2
        ang = math.atan(args.mu)
        O.materials[mat].frictionAngle = ang
        for i in O.interactions:
            i.phys.tangensOfFrictionAngle = math.tan(ang)
        triax.maxUnbalanced = args.unbal2
    else:
        report()
        finish()


def finish():
    O.pause()
    if phase[0] == 3:   # already written (hook may fire once more before the pause)
        return
    phase[0] = 3
    p, s = mean_stress()
    H = O.cell.hSize
    Hl = [[H[i, j] for j in range(3)] for i in range(3)]
    sph = []
    for b in O.bodies:
        w = O.cell.wrap(b.state.pos)
        sph.append((w[0], w[1], w[2], b.shape.radius))
    comments = [
        'dense periodic packing generated by bench/peers/make_packing_yade.py (YADE %s)' % yade.config.version,
        'n=%d seed=%d target_p=%.6g Pa achieved_p=%.6g Pa (sxx=%.6g syy=%.6g szz=%.6g, compression>0)'
        % (len(sph), args.seed, args.p, p, -s[0, 0], -s[1, 1], -s[2, 2]),
        'porosity=%.5f coordination=%.4f unbalanced=%.3g iterations=%d' % (porosity(), utils.avgNumInteractions(),
                                                                             utils.unbalancedForce(), O.iter),
        'compaction with mu=0 (tolerance %g), then mu=%g (tolerance %g); Ec=%g alpha_t=%g alpha_r=%g eta_r=%g '
        'density=%g damping=%g' % (args.unbal1, args.mu, args.unbal2, pl.EC, pl.ALPHA_T, pl.ALPHA_R, pl.ETA_R, pl.DENSITY, pl.LOCAL_DAMPING),
        'PSD (mass): D10=%.4g D50=%.4g D60=%.4g mm Cu=%.3f dmin=%.4g dmax=%.4g mm'
        % (D10 * 1e3, D50 * 1e3, D60 * 1e3, D60 / D10, 2e3 * min(radii), 2e3 * max(radii)),
        'format: H (row-major, columns are cell edges) then x y z r per sphere, SI units',
    ]
    pl.write_packing(args.out, Hl, sph, comments)
    print('wrote %s (%d spheres), p=%.4g Pa, porosity=%.4f' % (args.out, len(sph), p, porosity()))
    sys.stdout.flush()


O.run(args.max_iter + 10, True)
if not os.path.exists(args.out):
    finish()
