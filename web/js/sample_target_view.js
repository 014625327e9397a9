// A sample_target campaign's report (`sample_target` of GET /api/campaigns/{id},
// jobs/sample_target.cpp): the targets, the answer (the probe nearest them) and whether it is
// within the tolerances, every probe in a table, and n0 against n_t with the target band (the
// secant search's path). Redrawn only when the report changed.
import { ChartView, colour } from './chart_view.js';
import { el, fmt } from './dom.js';
import { reportTable } from './report_table.js';

/// The connectivity the target names (z0 or zm0), if any.
function zKey(target) {
    return ['z0', 'zm0'].find((k) => target?.[k] !== undefined);
}

/// A probe is within the tolerances when its miss, in tolerances, is at most 1 (its mean over
/// the draws is within each: jobs/sample_target.cpp's reached).
const within = (p) => p.miss_in_tolerances !== null && p.miss_in_tolerances <= 1;

export class SampleTargetView {
    constructor(root) {
        this.root = root;
        this.signature = '';
        root.replaceChildren(
            el('h3', {}, 'target and answer'), el('div', { id: 'st-answer' }),
            el('h3', {}, 'probes'),
            el('div', { class: 'scroll-x', id: 'st-points', tabindex: 0, role: 'region', 'aria-label': 'probes' }),
            el('div', { class: 'fig-panels' }, el('div', { class: 'fig-panel' }, el('canvas', { id: 'st-chart' }))));
        this.chart = new ChartView(root.querySelector('#st-chart'));
    }

    /// The campaign view `c`, or null to hide.
    show(c) {
        this.root.hidden = !c;
        if (!c) return;
        const signature = JSON.stringify([c.id, c.state, c.sample_target, c.problem]);
        if (signature === this.signature) return;
        this.signature = signature;
        const st = c.sample_target || {};
        this.answer(c, st);
        this.points(st);
        this.draw(st);
    }

    answer(c, st) {
        const t = st.target || {}, z = zKey(t), b = st.best;
        const targetText = `n0 = ${fmt(t.n0)} ± ${fmt(t.n0_tolerance)}` + (z ? `, ${z} = ${fmt(t[z])} ± ${fmt(t.z_tolerance)}` : '') +
            ` at p0 = ${fmt(c.spec?.generate?.p0_kPa)} kPa, the mean over ${t.draws} draw(s)`;
        const parts = [el('p', { id: 'st-target' }, 'target: ' + targetText)];
        if (b) {
            parts.push(el('p', { id: 'st-best', dataset: { targetPorosity: String(b.target_porosity), adhesion: String(b.adhesion_kPa), n0: String(b.n0_mean) } },
                `${st.finished ? 'answer' : 'best so far'}: n_t = ${fmt(b.target_porosity)}, σ_A = ${fmt(b.adhesion_kPa)} kPa → n0 = ${fmt(b.n0_mean)} (spread ${fmt(b.n0_std)})` +
                (z ? `, ${z} = ${fmt(b[z + '_mean'])}` : '') + ` (round ${b.round}, probe ${b.probe})`));
        }
        const verdict = st.reached ? 'within the tolerance' : st.finished ? 'the tolerance was not met' : 'searching';
        parts.push(el('p', {}, el('span', { class: 'state ' + (st.reached ? 'done' : st.finished ? 'failed' : 'running'), id: 'st-reached', dataset: { reached: String(Boolean(st.reached)) } }, verdict),
            st.note ? ' ' + st.note : '', c.problem ? el('span', { class: 'problem' }, ' ' + c.problem) : ''));
        this.root.querySelector('#st-answer').replaceChildren(...parts);
    }

    points(st) {
        const z = zKey(st.target);
        const best = st.best;
        this.root.querySelector('#st-points').replaceChildren(reportTable({
            caption: 'every probe of the search',
            columns: [
                { key: 'round', label: 'round', value: (p) => p.round },
                { key: 'probe', label: 'probe', value: (p) => p.probe },
                { key: 'nt', label: 'n_t', value: (p) => p.target_porosity },
                { key: 'a', label: 'σ_A [kPa]', value: (p) => p.adhesion_kPa },
                { key: 'n0', label: 'n0 mean', value: (p) => p.n0_mean },
                { key: 'n0_std', label: 'n0 spread', value: (p) => p.n0_std },
                { key: 'n0_draws', label: 'n0 per draw', value: (p) => p.n0_draws },
                ...(z ? [{ key: 'z', label: `${z} mean`, value: (p) => p[z + '_mean'] }] : []),
                { key: 'miss', label: 'miss [tolerances]', value: (p) => p.miss_in_tolerances },
                { key: 'within', label: 'within', value: (p) => p, text: (p) => (p.n0_mean === null ? '–' : within(p) ? 'yes' : 'no') },
                { key: 'failed', label: 'failed draws', value: (p) => p.failed },
            ],
            rows: st.points || [],
            isBest: (p) => best && p.round === best.round && p.probe === best.probe,
            rowData: (p) => ({ round: String(p.round), probe: String(p.probe) }),
        }));
    }

    /// n0 (mean over the draws) against n_t, probe by probe, and the target's band.
    draw(st) {
        const pts = (st.points || []).filter((p) => Number.isFinite(p.n0_mean)).map((p) => ({ x: p.target_porosity, y: p.n0_mean }));
        const t = st.target || {};
        const datasets = [{ key: 'probes', label: 'probes: n0 mean', points: pts, colour: colour(0), style: 'markers' }];
        if (pts.length) {
            const xs = pts.map((p) => p.x), ends = [Math.min(...xs), Math.max(...xs)];
            for (const [key, sign] of [['target_low', -1], ['target_high', 1]])
                datasets.push({ key, label: `target n0 ${sign < 0 ? '−' : '+'} ${fmt(t.n0_tolerance)}`, points: ends.map((x) => ({ x, y: t.n0 + sign * t.n0_tolerance })), colour: colour(1), style: 'regression' });
        }
        this.chart.draw({ title: 'n0 against n_t', xLabel: 'target porosity n_t (step 1) [-]', yLabel: 'porosity n0 after step 3 [-]', datasets });
    }
}
