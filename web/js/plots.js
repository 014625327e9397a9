// The plots of the curve viewer: which columns of a series (or of a reference CSV) go on which
// axis. Column names are those of the tests' main series (jobs/state_point.cpp).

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
        id: 'cycles', title: "Δu and p' vs cycles",
        x: { col: 'cycle', label: 'cycles N' },
        y: [{ col: 'du_kPa', label: 'Δu', name: 'Δu' }, { col: 'p_kPa', label: "p'", name: "p'", dash: [6, 4] }],
        yLabel: "Δu, p' [kPa]",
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

/// The columns a job's main series must deliver for every plot but the liquefaction curve.
export const SERIES_COLUMNS = [...new Set(PLOTS.filter((p) => !p.liquefaction)
    .flatMap((p) => [p.x.col, ...p.y.map((y) => y.col)]))];
