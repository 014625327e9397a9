// The liquefaction curve: the cyclic stress ratio CSR = q_cyc / (2 p0) against the number of
// cycles to liquefaction N, with the regression CSR = a + b log10(N) over the runs that
// liquefied (runs that reached max_cycles are run-outs: shown, not fitted).

/// Least squares of y = intercept + slope * log10(x); null below two distinct N.
export function fitLogLine(points) {
    const pts = points.filter((p) => p.x > 0 && Number.isFinite(p.y));
    if (pts.length < 2) return null;
    const xs = pts.map((p) => Math.log10(p.x)), ys = pts.map((p) => p.y);
    const n = pts.length;
    const mx = xs.reduce((a, b) => a + b) / n, my = ys.reduce((a, b) => a + b) / n;
    let sxx = 0, sxy = 0, syy = 0;
    for (let i = 0; i < n; ++i) {
        sxx += (xs[i] - mx) ** 2;
        sxy += (xs[i] - mx) * (ys[i] - my);
        syy += (ys[i] - my) ** 2;
    }
    if (sxx === 0) return null;
    const slope = sxy / sxx;
    return { slope, intercept: my - slope * mx, r2: syy === 0 ? 1 : (sxy * sxy) / (sxx * syy), n };
}

/// The regression line's two ends over [xmin, xmax] (a straight line on a log-N axis).
export function lineOver(fit, xmin, xmax) {
    return [xmin, xmax].map((x) => ({ x, y: fit.intercept + fit.slope * Math.log10(x) }));
}

/// One cyclic job's point: CSR from its summary (the ratio the test ran at, whether its spec gave
/// q_cyc_kPa or cyclic_stress_ratio), else from its spec; N from its summary; null for a job
/// that is not a finished cyclic test.
export function jobLiquefactionPoint(detail, firstP) {
    if (detail.kind !== 'cyclic_undrained' || detail.state !== 'done' || !detail.summary) return null;
    const s = detail.summary, spec = detail.spec;
    let csr = s.cyclic_stress_ratio ?? spec.cyclic_stress_ratio;
    if (!Number.isFinite(csr)) {
        const p0 = spec.p0_kPa ?? spec.sample?.generate?.p0_kPa ?? firstP;
        csr = p0 > 0 ? (s.q_cyc_kPa ?? spec.q_cyc_kPa) / (2 * p0) : NaN;
    }
    if (!Number.isFinite(csr)) return null;
    if (s.liquefied && s.N_liq > 0) return { x: s.N_liq, y: csr, liquefied: true };
    const n = s.cycles_run ?? spec.max_cycles;
    return n > 0 ? { x: n, y: csr, liquefied: false } : null;
}

/// A line of the given slope through the centre (mean log10 N, mean CSR) of `points`.
export function slopeThrough(points, slope) {
    const xs = points.map((p) => Math.log10(p.x)), ys = points.map((p) => p.y);
    const mx = xs.reduce((a, b) => a + b, 0) / xs.length, my = ys.reduce((a, b) => a + b, 0) / ys.length;
    return { slope, intercept: my - slope * mx };
}
