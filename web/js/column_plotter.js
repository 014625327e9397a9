// The job panel's column plotter: any column of any of the job's series against any other,
// drawn by the page's chart code (chart_view.js: an axis over every point, round ticks, wheel
// zoom and drag pan). Strains are shown in %, as everywhere on the page (units.js).
import { api } from './api.js';
import { ChartView, colour } from './chart_view.js';
import { rowsToPoints } from './curve_viewer.js';
import { el } from './dom.js';
import { columnName, columnUnit, displayFactor, isStrain } from './units.js';

// Units the service's column names carry in their suffix (jobs/state_point.cpp), for the
// columns units.js does not name.
const SUFFIX_UNITS = [[/_kPa$/, 'kPa'], [/_deg$/, '°'], [/_mm$/, 'mm'], [/_J$/, 'J'], [/^time$/, 's']];

/// "p' [kPa]": the axis label chart_view.js reads the unit of (for the read-out and tooltip).
export function axisLabel(col) {
    const known = columnUnit(col) || (isStrain(col) ? '%' : '');
    if (known) return `${columnName(col, false)} [${known}]`;
    const suffix = SUFFIX_UNITS.find(([re]) => re.test(col));
    // "sigma_A_kPa" reads "sigma_A [kPa]": the unit said once
    return suffix ? `${col.replace(suffix[0], '') || col} [${suffix[1]}]` : columnName(col, false);
}

// The columns first offered on each axis, where the series has them.
const PREFERRED_X = ['eps1', 'cycle', 'step', 'time'];
const PREFERRED_Y = ['q_kPa', 'du_max_kPa', 'n', 'p_kPa'];

/// The columns a program's main series is first shown in, from its stages (the stored spec
/// holds a preset's stages): a shear component that moves gives tau against gamma of that
/// component; stages that strain 11 alone, 22 and 33 held (a K0 compression), give the
/// horizontal stress against the vertical; else null (the columns of every test).
export function programColumns(spec) {
    const stages = spec?.kind === 'program' && Array.isArray(spec.stages) ? spec.stages : [];
    const held = (c) => c && c.rate === 0;
    for (const shear of ['12', '13', '23'])
        if (stages.some((st) => st.control?.[shear] && !held(st.control[shear]))) return { x: `gamma${shear}`, y: `s${shear}_kPa` };
    const oedometric = (st) => st.control?.['11']?.rate && held(st.control['22']) && held(st.control['33']);
    if (stages.length && stages.every(oedometric)) return { x: 's1_kPa', y: 's2_kPa' };
    return null;
}

export class ColumnPlotter {
    /// `root` gets the three pickers, the chart and a note; ids start with `prefix`.
    constructor(root, prefix) {
        this.root = root;
        this.prefix = prefix;
        this.job = null;
        this.preferred = { x: PREFERRED_X, y: PREFERRED_Y };
        this.ticket = 0;
        const pick = (name, label) => el('label', { for: `${prefix}-${name}` }, label + ' ',
            el('select', { id: `${prefix}-${name}`, onchange: () => (name === 'series' ? this.pickColumns() : this.draw()) }));
        root.replaceChildren(
            el('form', { class: 'plotter-form', 'aria-label': 'plot two columns of a series', onsubmit: (e) => { e.preventDefault(); this.draw(); } },
                pick('series', 'series'), pick('x', 'x'), pick('y', 'y')),
            el('div', { class: 'chart-box small' }, el('canvas', { id: `${prefix}-chart` })),
            el('p', { class: 'note', id: `${prefix}-plot-note`, 'aria-live': 'polite' }));
        this.chart = new ChartView(root.querySelector(`#${prefix}-chart`));
    }

    select(name) {
        return this.root.querySelector(`#${this.prefix}-${name}`);
    }

    /// Shows job `job` (its detail): its series in the picker, the first drawn. The same job
    /// again (a poll of a running job) keeps what was picked.
    show(job) {
        const same = this.job?.id === job.id;
        this.job = job;
        const program = programColumns(job.spec);
        this.preferred = { x: program ? [program.x, ...PREFERRED_X] : PREFERRED_X, y: program ? [program.y, ...PREFERRED_Y] : PREFERRED_Y };
        const series = job.series || [];
        // a test's own series first ("main"), not its sample's generation
        const chosen = same ? this.select('series').value : (series.find((s) => s.name === 'main') || series[0])?.name;
        this.select('series').replaceChildren(...series.map((s) =>
            el('option', { value: s.name, selected: s.name === chosen }, `${s.name} (${s.rows} rows)`)));
        this.pickColumns(same);
    }

    /// The x and y pickers for the chosen series; `keep` keeps their choice where it still exists.
    pickColumns(keep = false) {
        const info = this.seriesInfo();
        const cols = info?.columns || [];
        for (const [axis, preferred, fallback] of [['x', this.preferred.x, 0], ['y', this.preferred.y, 1]]) {
            const s = this.select(axis), before = keep ? s.value : '';
            const value = cols.includes(before) ? before : preferred.find((c) => cols.includes(c)) || cols[Math.min(fallback, cols.length - 1)];
            s.replaceChildren(...cols.map((c) => el('option', { value: c, selected: c === value }, axisLabel(c))));
        }
        this.draw();
    }

    seriesInfo() {
        const name = this.select('series').value;
        return (this.job?.series || []).find((s) => s.name === name) || null;
    }

    /// Fetches the two columns and draws them; of overlapping calls, the last wins.
    async draw() {
        const ticket = ++this.ticket;
        const note = this.root.querySelector(`#${this.prefix}-plot-note`);
        const info = this.seriesInfo(), x = this.select('x').value, y = this.select('y').value;
        if (!info || !x || !y) {
            this.chart.clear();
            note.textContent = 'This job has no series to plot (yet).';
            return;
        }
        const s = await api.series(this.job.id, info.name, [...new Set([x, y])]);
        if (ticket !== this.ticket) return;
        const col = (c) => s.data[s.columns.indexOf(c)];
        const points = rowsToPoints(col(x), col(y), false, displayFactor(x), displayFactor(y));
        this.chart.draw({
            title: `job ${this.job.id}: ${columnName(y, false)} vs ${columnName(x, false)} (${info.name})`,
            xLabel: axisLabel(x), yLabel: axisLabel(y),
            datasets: [{ key: `${info.name}:${x}:${y}`, label: `job ${this.job.id} ${info.name}`, points, colour: colour(0) }],
        });
        this.canvas().dataset.columns = `${x},${y}`;
        note.textContent = points.length ? `${points.length} of ${s.rows} rows plotted${s.partial ? ' (the job is still running: the rows so far)' : ''}` : 'no rows to plot yet';
    }

    canvas() {
        return this.root.querySelector(`#${this.prefix}-chart`);
    }
}
