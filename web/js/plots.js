// The plots of the curve viewer: which columns of which series of a job (or of a reference CSV)
// go on which axis. Column names are those of the tests' series (jobs/state_point.cpp, and the
// cyclic test's per-cycle table in jobs/paths/cyclic.cpp); `series` defaults to "main". Strains
// are stored as fractions and shown in % (units.js), as the paper's figures show them.

export const PLOTS = [
    {
        id: 'q_eps1', title: 'q vs ε1',
        x: { col: 'eps1', label: 'ε1 [%]' }, y: [{ col: 'q_kPa', label: 'q [kPa]' }],
    },
    {
        id: 'epsv_eps1', title: 'εv vs ε1',
        x: { col: 'eps1', label: 'ε1 [%]' }, y: [{ col: 'eps_v', label: 'εv [%]' }],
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
        y: [{ col: 'du_max_kPa', label: 'Δu max', name: 'Δu max', pointStyle: 'circle' },
            { col: 'p_min_kPa', label: "p' min", name: "p' min", dash: [6, 4], pointStyle: 'triangle' }],
        yLabel: "Δu (max of the cycle), p' (min of the cycle) [kPa]",
    },
    {
        id: 'liquefaction', title: 'liquefaction curve',
        x: { col: 'N_liq', label: 'cycles to liquefaction N (log)', log: true },
        y: [{ col: 'CSR', label: 'CSR = q_cyc / (2 p0) [-]' }],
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

/// The paper's regression slopes of the liquefaction curve (Fig. 15: CSR against log10 N), drawn
/// as overlays through the centre of the runs shown, so that a slope can be compared by eye.
export const PAPER_SLOPES = [
    { key: 'paper-model', label: 'paper, model: slope −0.0365', slope: -0.0365 },
    { key: 'paper-experiments', label: 'paper, experiments: slope −0.0299', slope: -0.0299 },
];
