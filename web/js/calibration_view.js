// A calibration campaign's report (`calibration` of GET /api/campaigns/{id}, jobs/calibration.cpp):
// where the search stands (evaluations of the budget, batches, stages), the best parameters with
// the spread the report gives, the objective against evaluation and against wall time, the best
// evaluation's curves over the references (per state, one colour per reference), and every
// evaluation in a table that sorts. Shown again on each of the campaign view's polls; redrawn
// only when the report changed, so that a sort or the keyboard focus survives a poll.
import { ChartView, colour } from './chart_view.js';
import { el, fmt } from './dom.js';
import { plotById } from './plots.js';
import { reportTable, scrolling } from './report_table.js';
import { displayFactor } from './units.js';

const ERROR_TERMS = [['q', 'q err'], ['ev', 'εv err'], ['q_end', 'q_end err'], ['q_start', 'q_start err']];

/// Batches the search has run: each is one point from every live optimiser of a stage, asked in
/// optimiser order (jobs/calibration.cpp's replay), so a batch starts where the optimiser index
/// does not go up.
export function batchesDone(evaluations) {
    let n = 0;
    evaluations.forEach((e, i) => { if (i === 0 || e.optimiser <= evaluations[i - 1].optimiser) ++n; });
    return n;
}

/// Points of the fitted curves' grid, in the units shown (strains in %). The grid starts at the
/// reference's first strain, which a round trip through a CSV can leave at 1e-16 instead of 0:
/// Chart.js would then label every tick from there ("2.00000000000001").
function curvePoints(xs, ys, xCol, yCol) {
    const pts = [];
    for (let i = 0; i < (xs || []).length; ++i) {
        const x = (Math.abs(xs[i]) < 1e-12 ? 0 : xs[i]) * displayFactor(xCol), y = ys?.[i] * displayFactor(yCol);
        if (Number.isFinite(x) && Number.isFinite(y) && ys[i] !== null) pts.push({ x, y });
    }
    return pts;
}

function identifiable(u) {
    if (!u) return '–';
    if (u.identifiable === null) return 'too few to tell';
    return u.identifiable ? 'yes' : 'no';
}

export class CalibrationView {
    constructor(root) {
        this.root = root;
        this.signature = '';
        this.sort = { key: 'eval', dir: 1 };
        this.fitViews = [];
        this.fitKey = '';
        root.replaceChildren(
            el('h3', {}, 'search'), el('div', { id: 'cal-status' }),
            el('h3', {}, 'best parameters'), el('div', { id: 'cal-best' }),
            el('h3', {}, 'objective'),
            el('div', { class: 'fig-panels' },
                el('div', { class: 'fig-panel' }, el('canvas', { id: 'cal-objective-eval' })),
                el('div', { class: 'fig-panel' }, el('canvas', { id: 'cal-objective-wall' }))),
            el('h3', {}, "the best evaluation's curves over the references"),
            el('p', { class: 'note', id: 'cal-fitted-note' }),
            el('div', { class: 'fig-panels', id: 'cal-fitted' }),
            el('h3', {}, 'evaluations'),
            el('div', { class: 'scroll-x', id: 'cal-evals', tabindex: 0, role: 'region', 'aria-label': 'evaluations' }));
        this.byEval = new ChartView(root.querySelector('#cal-objective-eval'));
        this.byWall = new ChartView(root.querySelector('#cal-objective-wall'));
    }

    /// The campaign view `c`, or null to hide.
    show(c) {
        this.root.hidden = !c;
        if (!c) return;
        const signature = JSON.stringify([c.id, c.state, c.counts, c.calibration, c.problem]);
        if (signature === this.signature) return;
        this.signature = signature;
        this.c = c;
        const cal = c.calibration || {};
        this.status(c, cal);
        this.best(c, cal);
        this.objective(cal);
        this.fitted(cal);
        this.evaluations(cal);
    }

    status(c, cal) {
        const evals = cal.evaluations || [];
        const open = (c.jobs || []).filter((j) => j.state === 'queued' || j.state === 'running');
        const running = [...new Set(open.map((j) => j.tags?.eval).filter((e) => e !== undefined))].sort((a, b) => a - b);
        const batchJobs = (c.jobs || []).filter((j) => running.includes(j.tags?.eval));
        const stageNow = batchJobs[0]?.tags?.stage;
        const lines = [
            el('p', {}, el('span', { class: 'state ' + c.state }, c.state), ' ',
                el('progress', { id: 'cal-progress', max: cal.budget || 1, value: evals.length, 'aria-label': 'evaluations of the budget' }), ' ',
                el('span', { id: 'cal-evaluations' }, `${evals.length} of ${cal.budget ?? '–'} evaluations`),
                `, ${batchesDone(evals)} batches done`,
                running.length ? `; running: evaluations ${running.join(', ')} of stage ${stageNow} (${batchJobs.filter((j) => j.state === 'done').length} of ${batchJobs.length} jobs done)` : '',
                cal.finished ? '; finished' : ''),
            el('p', { class: 'note' }, cal.method || ''),
        ];
        if (c.problem) lines.push(el('p', { class: 'problem', id: 'cal-problem' }, c.problem));
        lines.push(scrolling('stages of the search', reportTable({
            caption: 'stages of the search',
            columns: [
                { key: 'name', label: 'stage', value: (s) => s.name },
                { key: 'pass', label: 'pass', value: (s) => s.pass },
                { key: 'parameters', label: 'parameters', value: (s) => s.parameters },
                { key: 'terms', label: 'objective terms', value: (s) => s.terms },
                { key: 'budget', label: 'budget', value: (s) => s.budget },
                { key: 'constant_mu', label: 'constant μ', value: (s) => s.constant_mu },
            ],
            rows: cal.stages || [],
        })));
        this.root.querySelector('#cal-status').replaceChildren(...lines);
    }

    /// The best evaluation's parameters. The report's best.parameters are what the stage now
    /// running started from (the earlier stages' bests): the same at the end, but not while a
    /// stage runs, where best.eval already names a point of it.
    best(c, cal) {
        const b = cal.best || {};
        const found = (cal.evaluations || []).find((e) => e.eval === b.eval);
        const values = found?.parameters || b.parameters || {};
        const names = Object.keys(values);
        // a search that has ended without a best did not wait for one: every evaluation failed
        const over = cal.finished || ['done', 'failed', 'cancelled'].includes(c.state);
        const none = over ? 'No evaluation was scored (see the notes in the table): the values are the start.' : 'No evaluation has finished yet: the values are the start.';
        const head = b.eval === null || b.eval === undefined
            ? none
            : `evaluation ${b.eval}: objective ${fmt(b.objective)} (q and εv over all references: ${fmt(b.overall)})`;
        const u = (n) => b.uncertainty?.[n];
        this.root.querySelector('#cal-best').replaceChildren(el('p', { id: 'cal-best-eval' }, head), scrolling('best parameters', reportTable({
            caption: 'best parameters and their spread',
            columns: [
                { key: 'name', label: 'parameter', value: (n) => n },
                { key: 'value', label: 'best', value: (n) => values[n] },
                { key: 'pm', label: '±', value: (n) => u(n)?.plus_minus },
                { key: 'range', label: 'accepted range', value: (n) => u(n), text: (n) => (u(n) ? `${fmt(u(n).accepted_min)} – ${fmt(u(n).accepted_max)}` : '–') },
                { key: 'accepted', label: 'accepted evaluations', value: (n) => u(n)?.accepted },
                { key: 'fraction', label: 'of its range', value: (n) => u(n), text: (n) => (u(n) ? `${fmt(100 * u(n).fraction_of_range, 2)} %` : '–') },
                { key: 'identifiable', label: 'identifiable', value: (n) => u(n), text: (n) => identifiable(u(n)) },
                { key: 'note', label: 'note', value: (n) => u(n)?.note },
            ],
            rows: names,
            rowData: (n) => ({ param: n, value: String(values[n]) }),
        })));
    }

    /// The objective of each evaluation that ran (a failed or infeasible one scores a penalty
    /// that would flatten the axis: left out, and counted), and the best so far.
    objective(cal) {
        const evals = cal.evaluations || [];
        const cols = cal.progress?.columns || [];
        const rows = (cal.progress?.rows || []).map((r) => Object.fromEntries(cols.map((c, i) => [c, r[i]])));
        const ran = new Set(evals.filter((e) => e.state === 'done').map((e) => e.eval));
        const done = rows.filter((r) => ran.has(r.eval));
        const left = rows.length - done.length;
        const joint = done.every((r) => r.objective === r.overall);
        for (const [view, x, xLabel] of [[this.byEval, 'eval', 'evaluation number'], [this.byWall, 'ended_s', 'wall time since the campaign started [s]']]) {
            const pts = (y) => done.map((r) => ({ x: r[x], y: r[y] })).filter((p) => Number.isFinite(p.x) && Number.isFinite(p.y));
            const datasets = [
                { key: 'objective', label: 'objective', points: pts('objective'), colour: colour(0), style: 'markers' },
                { key: 'best', label: joint ? 'best so far' : 'best so far in the stage', points: pts('best_in_stage'), colour: colour(1) },
            ];
            if (!joint) datasets.push({ key: 'best_overall', label: 'best so far, q and εv overall', points: pts('best_overall'), colour: colour(2), dash: [6, 4] });
            view.draw({
                title: `objective vs ${xLabel.split(' [')[0]}`, subtitle: left ? `${left} failed or infeasible evaluation(s) not drawn` : '',
                xLabel, xInteger: x === 'eval', yLabel: 'objective (RMS error over the range) [-]', datasets,
            });
        }
    }

    /// Per state, q(ε1) and εv(ε1): each reference (markers) and the best evaluation's curve on it
    /// (a line of the same colour), on the comparison's grid (60 points).
    fitted(cal) {
        const fitted = cal.fitted || [];
        const states = [...new Set(fitted.map((f) => f.state))];
        const key = JSON.stringify(states);
        const box = this.root.querySelector('#cal-fitted');
        if (key !== this.fitKey) {
            for (const v of this.fitViews) v.chart?.destroy();
            box.replaceChildren(...states.flatMap((_, k) => ['q', 'ev'].map((p) =>
                el('div', { class: 'fig-panel' }, el('canvas', { id: `cal-fit-${p}-${k}` })))));
            this.fitViews = states.flatMap((_, k) => ['q', 'ev'].map((p) => new ChartView(box.querySelector(`#cal-fit-${p}-${k}`))));
            this.fitKey = key;
        }
        const missing = fitted.filter((f) => !f.curves).map((f) => `reference ${f.reference}${f.problem ? ': ' + f.problem : ''}`);
        this.root.querySelector('#cal-fitted-note').textContent = !fitted.length
            ? 'None yet: the curves come with the first finished evaluation.'
            : `evaluation ${cal.best?.eval}` + (missing.length ? `; no curves for ${missing.join(', ')}` : '');
        const plots = [[plotById('q_eps1'), 'q_kPa', 'eps1'], [plotById('epsv_eps1'), 'eps_v', 'eps_v_grid']];
        states.forEach((state, k) => plots.forEach(([plot, yCol, gridCol], p) => {
            const datasets = [];
            fitted.filter((f) => f.state === state && f.curves).forEach((f) => {
                const i = fitted.indexOf(f), c = f.curves, grid = c[gridCol] || c.eps1, name = `reference ${f.reference} (${fmt(f.p0_kPa)} kPa)`;
                datasets.push({ key: `reference:${f.reference}`, label: `${name}`, points: curvePoints(grid, c[yCol].ref, 'eps1', yCol), colour: colour(i), style: 'markers' });
                // a plain line, as the paper draws a model's curve over the experiment's symbols
                datasets.push({ key: `fit:${f.reference}`, label: `${name}: fit`, points: curvePoints(grid, c[yCol].sim, 'eps1', yCol), colour: colour(i), style: 'regression', dash: [] });
            });
            this.fitViews[2 * k + p].draw({ title: `${state}: ${plot.title}`, xLabel: plot.x.label, yLabel: plot.y[0].label, datasets });
        }));
    }

    evaluations(cal) {
        const evals = cal.evaluations || [];
        const names = Object.keys(cal.best?.parameters || evals[0]?.parameters || {});
        const columns = [
            { key: 'eval', label: 'eval', value: (e) => e.eval },
            { key: 'stage', label: 'stage', value: (e) => e.stage },
            { key: 'optimiser', label: 'optimiser', value: (e) => e.optimiser },
            { key: 'state', label: 'state', value: (e) => e.state, text: (e) => e.state + (e.note ? ` (${e.note})` : '') },
            ...names.map((n) => ({ key: 'p:' + n, label: n, value: (e) => e.parameters?.[n] })),
            { key: 'objective', label: 'objective', value: (e) => e.objective },
            { key: 'overall', label: 'overall', value: (e) => e.overall },
            ...ERROR_TERMS.map(([t, label]) => ({ key: 'e:' + t, label, value: (e) => e.errors?.[t] })),
            { key: 'job_s', label: 'job time [s]', value: (e) => e.job_s },
            { key: 'ended_s', label: 'ended at [s]', value: (e) => e.ended_s },
        ];
        const best = cal.best?.eval;
        this.root.querySelector('#cal-evals').replaceChildren(reportTable({
            caption: 'every evaluation of the calibration', columns, rows: evals, sort: this.sort,
            isBest: (e) => e.eval === best,
            rowData: (e) => ({ eval: String(e.eval) }),
            onSort: (sort) => { this.sort = sort; this.evaluations(this.c.calibration || {}); this.root.querySelector(`#cal-evals [data-sort="${CSS.escape(sort.key)}"]`)?.focus(); },
        }));
    }
}
