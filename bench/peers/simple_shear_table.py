#!/usr/bin/env python3
"""The table of bench/peers/simple_shear_compare.sh: vsl's simple shear against YADE's.

    python3 bench/peers/simple_shear_table.py WORK

WORK holds vsl.csv (gamma12, s12_kPa, s1_kPa, s2_kPa, s3_kPa, eps_v), vsl.show, vsl.cpu, and per
YADE run TAG (yade, yade_pure) TAG.csv, TAG.log and TAG.cpu ("user system wall" of
/usr/bin/time). Each curve is interpolated linearly in gamma; relative differences are
(YADE - vsl) / vsl.
"""
import csv
import json
import os
import re
import sys

GAMMAS = (0.005, 0.01, 0.02)


def read_curve(path, g, tau, sv, s2, s3, ev):
    rows = [r for r in csv.reader(line for line in open(path) if not line.startswith('#'))]
    head, body = rows[0], rows[1:]
    col = [head.index(c) for c in (g, tau, sv, s2, s3, ev)]
    return [tuple(float(r[c]) for c in col) for r in body if r]


def at(curve, gamma, k):
    """Column k of the curve at gamma (linear between the rows that bracket it)."""
    for a, b in zip(curve, curve[1:]):
        if a[0] <= gamma <= b[0] and b[0] > a[0]:
            w = (gamma - a[0]) / (b[0] - a[0])
            return a[k] + w * (b[k] - a[k])
    return float('nan')


def cpu(path):
    user, system, wall = (float(x) for x in open(path).read().split()[-3:])
    return user + system, wall


def runs(work):
    """{tag: (curve, info)} for vsl and the YADE runs that finished."""
    out = {}
    show = open(os.path.join(work, 'vsl.show')).read()
    s = json.loads(show.split('summary:\n', 1)[1].split('\nseries', 1)[0])
    stage = s['stages']['simple shear']
    c, w = cpu(os.path.join(work, 'vsl.cpu'))
    out['vsl'] = (read_curve(os.path.join(work, 'vsl.csv'), 'gamma12', 's12_kPa', 's1_kPa',
                             's2_kPa', 's3_kPa', 'eps_v'),
                  {'steps': stage['steps'], 'dt': s['dt'], 'n': s['n0'], 'cpu': c, 'wall': w,
                   'sv_err': s['max_stress_error']})
    for tag in ('yade', 'yade_pure'):
        log = os.path.join(work, tag + '.log')
        if not os.path.exists(log):
            continue
        m = re.search(r'^RESULT .*$', open(log).read(), re.M)
        if not m:
            print('# %s failed: see %s' % (tag, log))
            continue
        kv = dict(t.split('=', 1) for t in m.group(0).split()[1:])
        c, w = cpu(os.path.join(work, tag + '.cpu'))
        out[tag] = (read_curve(os.path.join(work, tag + '.csv'), 'gamma12', 'tau_kPa', 'sv_kPa',
                               's22_kPa', 's33_kPa', 'eps_v'),
                    {'steps': int(kv['steps']), 'dt': float(kv['dt']), 'n': float(kv['n0']),
                     'cpu': c, 'wall': w, 'sv_err': float(kv['max_sv_error'])})
    return out


def peak(curve):
    return max(curve, key=lambda r: r[1])


def rel(a, b):
    return (a - b) / b if b else float('nan')


def main(work):
    data = runs(work)
    ref = data['vsl'][0]
    print('\n## Runs (CPU and wall: the whole process, consolidation included)\n')
    print('%-10s %8s %11s %8s %9s %8s %9s %9s %8s %8s' % (
        'run', 'steps', 'dt s', 'n', 'sv0 kPa', 'tau_pk', 'gamma_pk', 'sv err', 'CPU s',
        'wall s'))
    for tag, (curve, info) in data.items():
        pk = peak(curve)
        print('%-10s %8d %11.4e %8.5f %9.2f %8.2f %9.4f %9.1e %8.1f %8.1f' % (
            tag, info['steps'], info['dt'], info['n'], curve[0][2], pk[1], pk[0],
            info['sv_err'], info['cpu'], info['wall']))
    for tag in [t for t in data if t != 'vsl']:
        cur = data[tag][0]
        print('\n## %s against vsl: tau = s12, sigma_v = s11 (kPa), rel = (%s - vsl) / vsl\n'
              % (tag, tag))
        print('%-12s %9s %9s %8s %9s %9s %9s %8s %9s' % (
            'gamma', 'tau vsl', 'tau ' + tag[:4], 'rel', 'sv vsl', 'sv ' + tag[:4], 'rel',
            's22 vsl', 's22 ' + tag[:4]))
        for g in GAMMAS:
            tv, ty, sv, sy = at(ref, g, 1), at(cur, g, 1), at(ref, g, 2), at(cur, g, 2)
            print('%-12s %9.2f %9.2f %+8.2f%% %9.2f %9.2f %+8.2f%% %8.1f %9.1f' % (
                '%.3g %%' % (100 * g), tv, ty, 100 * rel(ty, tv), sv, sy, 100 * rel(sy, sv),
                at(ref, g, 3), at(cur, g, 3)))
        pv, py = peak(ref), peak(cur)
        print('%-12s %9.2f %9.2f %+8.2f%% %9.2f %9.2f %+8.2f%%   gamma_peak %.4f / %.4f' % (
            'peak', pv[1], py[1], 100 * rel(py[1], pv[1]), pv[2], py[2], 100 * rel(py[2], pv[2]),
            pv[0], py[0]))
        # the end: the largest gamma both curves reach (vsl's last step overshoots a little)
        g = min(ref[-1][0], cur[-1][0])
        te, tc, se, sc = at(ref, g, 1), at(cur, g, 1), at(ref, g, 2), at(cur, g, 2)
        print('%-12s %9.2f %9.2f %+8.2f%% %9.2f %9.2f %+8.2f%%   eps_v %.4f / %.4f' % (
            'end %.3g %%' % (100 * g), te, tc, 100 * rel(tc, te), se, sc, 100 * rel(sc, se),
            at(ref, g, 5), at(cur, g, 5)))
        pre = [r for r in ref if 0.005 <= r[0] <= pv[0]]
        d = [rel(at(cur, r[0], 1), r[1]) for r in pre]
        print('tau over vsl\'s rows with 0.5 %% <= gamma <= its peak: max |rel| %.2f %%, '
              'mean rel %+.2f %% (%d rows); tau_peak / sv at the peak: vsl %.4f, %s %.4f'
              % (100 * max(abs(x) for x in d), 100 * sum(d) / len(d), len(d),
                 pv[1] / pv[2], tag, py[1] / py[2]))


if __name__ == '__main__':
    main(sys.argv[1])
