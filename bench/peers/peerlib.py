#!/usr/bin/env python3
"""Shared helpers for the benchmark peers (YADE, LAMMPS).

Pure Python (no numpy) so it runs both inside YADE's interpreter and under any
python3.  Command line:

    python3 peerlib.py dt   PACKING   # prints the default fixed time step
    python3 peerlib.py info PACKING   # prints a short summary of the packing

Packing text format (the engine's import/export format):
  * lines starting with '#' are comments (blank lines are ignored too);
  * first non-comment line: 9 numbers, the 3x3 cell matrix H in row-major
    order whose COLUMNS are the cell edge vectors (SI metres);
    for a box: "Lx 0 0 0 Ly 0 0 0 Lz";
  * then one sphere per line: "x y z r" (metres, positions inside the cell).
"""
import math
import sys

# ---------------------------------------------------------------------------
# Contact model of Sibille et al. 2021 as used for the benchmark
# ---------------------------------------------------------------------------
EC = 500e6          # Pa, kn = EC * Rmean, Rmean = 2 R1 R2 / (R1 + R2)
ALPHA_T = 0.3       # kt = ALPHA_T * kn
MU = 0.5            # Coulomb friction coefficient (constant for the bench)
ALPHA_R = 5.0       # kr = ALPHA_R * R1 * R2 * kt
ETA_R = 0.25        # |Mr| <= |Fn| * ETA_R * min(R1, R2)
MU_MIN = 0.35       # Eq. 4: mu at a large contact normal stress
MU_MAX = 1.22       # Eq. 4: mu at a nil contact normal stress
SIGMA_REF = 167e3   # Pa, Eq. 4's sigma_c^R
DENSITY = 2650.0    # kg/m^3
LOCAL_DAMPING = 0.2 # Cundall local (non-viscous) damping where the peer has it
DT_FACTOR = 0.5     # dt = DT_FACTOR * sqrt(m_min / kn_max)
STRAIN_RATE = 0.01  # 1/s, axial (z) compression rate, true strain rate


def read_packing(path):
    """Return (H, spheres): H as a 3x3 list of rows (columns = cell edges),
    spheres as a list of (x, y, z, r) tuples."""
    H = None
    spheres = []
    with open(path) as f:
        for lineno, line in enumerate(f, 1):
            s = line.strip()
            if not s or s.startswith('#'):
                continue
            vals = s.split()
            if H is None:
                if len(vals) != 9:
                    raise ValueError("%s:%d: expected 9 numbers for the cell matrix, got %d"
                                     % (path, lineno, len(vals)))
                v = [float(t) for t in vals]
                H = [v[0:3], v[3:6], v[6:9]]
                continue
            if len(vals) != 4:
                raise ValueError("%s:%d: expected 'x y z r', got %d fields" % (path, lineno, len(vals)))
            x, y, z, r = (float(t) for t in vals)
            if not r > 0:
                raise ValueError("%s:%d: non-positive radius" % (path, lineno))
            spheres.append((x, y, z, r))
    if H is None:
        raise ValueError("%s: no cell matrix line" % path)
    if not spheres:
        raise ValueError("%s: no spheres" % path)
    return H, spheres


def write_packing(path, H, spheres, comments=()):
    with open(path, 'w') as f:
        for c in comments:
            f.write('# %s\n' % c)
        f.write(' '.join('%.12g' % H[i][j] for i in range(3) for j in range(3)) + '\n')
        for (x, y, z, r) in spheres:
            f.write('%.10g %.10g %.10g %.10g\n' % (x, y, z, r))


def det3(H):
    return (H[0][0] * (H[1][1] * H[2][2] - H[1][2] * H[2][1])
            - H[0][1] * (H[1][0] * H[2][2] - H[1][2] * H[2][0])
            + H[0][2] * (H[1][0] * H[2][1] - H[1][1] * H[2][0]))


def inv3(H):
    d = det3(H)
    if d == 0:
        raise ValueError("singular cell matrix")
    a, b, c = H[0]
    d_, e, f = H[1]
    g, h, i = H[2]
    return [[(e * i - f * h) / d, (c * h - b * i) / d, (b * f - c * e) / d],
            [(f * g - d_ * i) / d, (a * i - c * g) / d, (c * d_ - a * f) / d],
            [(d_ * h - e * g) / d, (b * g - a * h) / d, (a * e - b * d_) / d]]


def matvec(M, v):
    return [M[i][0] * v[0] + M[i][1] * v[1] + M[i][2] * v[2] for i in range(3)]


def normalize_cell(H, spheres):
    """Rotate the cell to the upper-triangular form used by LAMMPS (a along x,
    b in the xy plane) and reduce the tilts to |xy|,|xz| <= lx/2, |yz| <= ly/2
    (same periodic lattice, so the same packing).  Returns (Hn, spheres_n,
    (lx, ly, lz, xy, xz, yz)), positions wrapped into the new cell.  For a box
    or an already upper-triangular, reduced H this changes nothing but the
    wrapping.  The axial (z) direction is the normal of the (a, b) face."""
    a = [H[0][0], H[1][0], H[2][0]]
    b = [H[0][1], H[1][1], H[2][1]]
    c = [H[0][2], H[1][2], H[2][2]]

    def dot(u, v):
        return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]

    if det3(H) <= 0:
        raise ValueError('cell matrix must have a positive determinant')
    lx = math.sqrt(dot(a, a))
    xy = dot(b, a) / lx
    ly = math.sqrt(max(dot(b, b) - xy * xy, 0.0))
    xz = dot(c, a) / lx
    yz = (dot(b, c) - xy * xz) / ly
    lz = math.sqrt(max(dot(c, c) - xz * xz - yz * yz, 0.0))
    # lattice reduction (integer combinations of the edges: same lattice)
    k = round(yz / ly)
    yz -= k * ly
    xz -= k * xy
    xz -= round(xz / lx) * lx
    xy -= round(xy / lx) * lx
    Hn = [[lx, xy, xz], [0.0, ly, yz], [0.0, 0.0, lz]]
    # rotation x' = R x (rows of R: orthonormal frame e1 || a, e2 in (a,b) plane)
    e1 = [t / lx for t in a]
    e2 = [b[i] - dot(b, e1) * e1[i] for i in range(3)]
    n2 = math.sqrt(dot(e2, e2))
    e2 = [t / n2 for t in e2]
    e3 = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]]
    R = [e1, e2, e3]
    Hninv = inv3(Hn)
    out = []
    for (x, y, z, r) in spheres:
        q = matvec(R, [x, y, z])
        s = matvec(Hninv, q)
        s = [si - math.floor(si) for si in s]
        q = matvec(Hn, s)
        out.append((q[0], q[1], q[2], r))
    return Hn, out, (lx, ly, lz, xy, xz, yz)


def kn_pair(r1, r2):
    return EC * 2.0 * r1 * r2 / (r1 + r2)


def sphere_mass(r, rho=DENSITY):
    return rho * 4.0 / 3.0 * math.pi * r ** 3


def default_dt(spheres, factor=DT_FACTOR, rho=DENSITY):
    """0.5*sqrt(m_min/kn_max): lightest sphere against the stiffest possible
    contact (two largest spheres: kn = EC * r_max)."""
    rmin = min(s[3] for s in spheres)
    rmax = max(s[3] for s in spheres)
    return factor * math.sqrt(sphere_mass(rmin, rho) / kn_pair(rmax, rmax))


def summary(H, spheres):
    rs = [s[3] for s in spheres]
    vol = abs(det3(H))
    vs = sum(4.0 / 3.0 * math.pi * r ** 3 for r in rs)
    return ("particles=%d rmin=%.4g rmax=%.4g rmean=%.4g cell_volume=%.6g solid_fraction=%.4f"
            % (len(rs), min(rs), max(rs), sum(rs) / len(rs), vol, vs / vol))


def result_line(code, threads, particles, steps, seconds):
    return ("RESULT code=%s threads=%d particles=%d steps=%d seconds=%.4g particle_steps_per_s=%.3g"
            % (code, threads, particles, steps, seconds, particles * steps / seconds))


def main(argv):
    if len(argv) != 3 or argv[1] not in ('dt', 'info'):
        sys.stderr.write(__doc__)
        return 2
    H, spheres = read_packing(argv[2])
    if argv[1] == 'dt':
        print('%.6e' % default_dt(spheres))
    else:
        print(summary(H, spheres) + ' default_dt=%.6e' % default_dt(spheres))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
