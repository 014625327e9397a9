// The plots of the curve viewer: which columns of which series of a job (or of a reference CSV)
// go on which axis. Column names are those of the tests' series (jobs/state_point.cpp, and the
// cyclic test's per-cycle table in jobs/runner.cpp); `series` defaults to "main".

export const PLOTS = [
    {
        id: 'q_eps1', title: 'q vs ε1',
        x: { col: 'eps1', label: 'ε1 [-]' }, y: [{ col: 'q_kPa', label: 'q [kPa]' }],
    },
    {
        id: 'epsv_eps1', title: 'εv vs ε1',
        x: { col: 'eps1', label: 'ε1 [-]' }, y: [{ col: 'eps_v', label: 'εv [-]' }],
    },
    {
        id: 'q_p', title: "q vs p'",
        x: { col: 'p_kPa', label: "p' [kPa]" }, y: [{ col: 'q_kPa', label: 'q [kPa]' }],
    },
    {
        id: 'e_logp', title: "e vs log p'",
        x: { col: 'p_kPa', label: "p' [kPa] (log)", log: true }, y: [{ col: 'e', label: 'void ratio e [-]' }],
    },
    {
        // The main series' "cycle" counts whole half cycles (a staircase), so this plot uses the
        // per-cycle table: the largest Δu and the smallest p' of each cycle.
        id: 'cycles', title: "Δu and p' vs cycles", series: 'cycles',
        x: { col: 'cycle', label: 'cycles N' },
        y: [{ col: 'du_max_kPa', label: 'Δu max', name: 'Δu max' }, { col: 'p_min_kPa', label: "p' min", name: "p' min", dash: [6, 4] }],
        yLabel: "Δu (max of the cycle), p' (min of the cycle) [kPa]",
    },
    {
        id: 'liquefaction', title: 'liquefaction curve',
        x: { col: 'N_liq', label: 'cycles to liquefaction N (log)', log: true },
        y: [{ col: 'CSR', label: 'q_cyc / (2 p0)' }],
        liquefaction: true,
    },
];

export function plotById(id) {
    return PLOTS.find((p) => p.id === id);
}

export function seriesOf(plot) {
    return plot.series || 'main';
}

/// The columns the plots read from a job's series `name`.
export function columnsOf(name) {
    return [...new Set(PLOTS.filter((p) => !p.liquefaction && seriesOf(p) === name)
        .flatMap((p) => [p.x.col, ...p.y.map((y) => y.col)]))];
}
