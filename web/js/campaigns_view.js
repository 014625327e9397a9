// Campaigns (GET /api/campaigns): their list, and one campaign's jobs, table and, for a
// liquefaction campaign, its curve CSR = q_cyc / (2 p0) against N with the service's regression;
// a calibration's and a sample target's reports have views of their own. The open campaign is
// polled while any campaign runs. A service without the campaign routes (404) is told, not
// treated as an error.
import { api, ApiError } from './api.js';
import { CalibrationView } from './calibration_view.js';
import { ChartView, colour } from './chart_view.js';
import { download, el, fmt } from './dom.js';
import { CampaignForm } from './campaign_form.js';
import { ADAPTIVE_KINDS } from './campaign_kinds.js';
import { lineOver } from './liquefaction.js';
import { SampleTargetView } from './sample_target_view.js';

const POLL_MS = 2000;
const STATES = ['queued', 'running', 'done', 'failed', 'cancelled'];

function countsText(c = {}) {
    return STATES.filter((s) => c[s]).map((s) => `${c[s]} ${s}`).join(', ') || 'no jobs';
}

/// The campaign's state beside its job counts. A search that failed although none of its jobs
/// did says why (no evaluation could be scored, the tolerance was not met), so that "failed"
/// never stands bare beside "6 done".
function summaryText(c) {
    const counts = countsText(c.counts);
    if (c.state !== 'failed' || c.counts?.failed || c.counts?.cancelled) return `${c.kind}, ${c.state}: ${counts}`;
    const note = c.calibration?.evaluations?.find((e) => e.state === 'failed')?.note;
    const why = c.problem || (note ? `no evaluation could be scored: ${note}` : '') || (c.sample_target && !c.sample_target.reached ? 'the tolerance was not met' : '');
    return `${c.kind}, ${c.state}${why ? ` although no job failed (${why})` : ''}: ${counts}`;
}

function cellText(v) {
    if (v === null || v === undefined) return '–';
    if (typeof v === 'number') return fmt(v);
    return typeof v === 'object' ? JSON.stringify(v) : String(v);
}

function dataTable(columns, rows) {
    return el('table', { class: 'campaign-table' },
        el('thead', {}, el('tr', {}, columns.map((c) => el('th', {}, c)))),
        el('tbody', {}, rows.map((r) => el('tr', {}, r.map((v) => el('td', {}, cellText(v)))))));
}

export class CampaignsView {
    /// `onPlotJobs(ids)` opens jobs in the curve viewer, `onLiquefaction(ids)` on its
    /// liquefaction curve.
    constructor(root, { onPlotJobs, onLiquefaction }) {
        this.root = root;
        this.onPlotJobs = onPlotJobs;
        this.onLiquefaction = onLiquefaction;
        this.current = null; // the open campaign's view, as last fetched
        this.currentId = null; // the one asked for last (a click, a submission)
        this.opens = 0;
        this.timer = null;
        this.refreshes = 0;
        root.replaceChildren(
            el('div', { id: 'campaign-form-box', class: 'card' }),
            el('div', { id: 'campaign-list', class: 'card scroll-x', tabindex: 0, role: 'region', 'aria-label': 'campaigns' }),
            el('div', { id: 'campaign-detail', class: 'card', hidden: true },
                el('h2', { id: 'campaign-title' }),
                el('p', { id: 'campaign-summary' }),
                el('div', { class: 'campaign-actions' },
                    el('button', { class: 'small', id: 'campaign-cancel', onclick: () => this.cancel() }, 'cancel campaign'),
                    el('button', { class: 'small', id: 'campaign-plot', onclick: () => this.plotTests() }, 'plot its tests'),
                    el('button', { class: 'small', id: 'campaign-png', onclick: () => download(`campaign-${this.current.id}-liquefaction.png`, this.chart.png()) }, 'Export PNG')),
                el('div', { class: 'campaign-body' },
                    el('div', { id: 'campaign-tables' }),
                    el('div', { class: 'chart-box small', id: 'campaign-chart-box' }, el('canvas', { id: 'campaign-chart' }))),
                el('div', { id: 'campaign-calibration', hidden: true }),
                el('div', { id: 'campaign-sample-target', hidden: true })));
        this.chart = new ChartView(root.querySelector('#campaign-chart'));
        this.calibration = new CalibrationView(root.querySelector('#campaign-calibration'));
        this.sampleTarget = new SampleTargetView(root.querySelector('#campaign-sample-target'));
        this.form = new CampaignForm(root.querySelector('#campaign-form-box'), { onQueued: (id) => { this.currentId = id; this.refresh(); } });
    }

    /// Its tests only (a generation job has no test curve); a liquefaction curve's open on it.
    plotTests() {
        const c = this.current;
        const ids = (c?.jobs || []).filter((j) => j.kind !== 'generate').map((j) => j.id);
        if (c?.kind === 'liquefaction_curve') this.onLiquefaction(ids);
        else this.onPlotJobs(ids);
    }

    async refresh() {
        clearTimeout(this.timer);
        // a refresh asked while one is under way (a submission, a tab) takes over its polling:
        // two would each set a timer, and the open campaign (a calibration is replayed on each
        // GET) would be fetched twice as often from then on
        const asked = ++this.refreshes;
        const list = this.root.querySelector('#campaign-list');
        let campaigns;
        try {
            campaigns = (await api.campaigns()).campaigns;
        } catch (e) {
            if (e instanceof ApiError && (e.status === 404 || e.status === 405)) {
                list.replaceChildren(el('p', { class: 'note', id: 'campaigns-unavailable' }, 'This service has no campaigns (GET /api/campaigns is not there).'));
                return;
            }
            throw e;
        }
        list.replaceChildren(campaigns.length
            ? el('table', { class: 'campaigns' },
                el('thead', {}, el('tr', {}, ['id', 'kind', 'name', 'state', 'jobs', ''].map((h) => el('th', { scope: 'col' }, h || el('span', { class: 'visually-hidden' }, 'actions'))))),
                el('tbody', {}, campaigns.map((c) => el('tr', { dataset: { campaign: c.id } },
                    el('td', {}, String(c.id)), el('td', {}, c.kind), el('td', {}, c.name || ''),
                    el('td', {}, el('span', { class: 'state ' + c.state }, c.state)), el('td', {}, countsText(c.counts)),
                    el('td', {}, el('button', { class: 'small', onclick: () => this.open(c.id) }, 'open'))))))
            : el('p', { class: 'note' }, 'No campaigns yet: start one above (or POST /api/campaigns).'));
        if (this.currentId) await this.open(this.currentId);
        const active = campaigns.some((c) => c.state === 'queued' || c.state === 'running');
        if (active && asked === this.refreshes) this.timer = setTimeout(() => this.refresh(), POLL_MS);
    }

    async open(id) {
        // the campaign asked for last is shown: a poll's fetch of the one open before a click
        // (slower: a calibration is replayed) must not land after the click's
        this.currentId = id;
        const asked = ++this.opens;
        const c = await api.campaign(id);
        if (asked !== this.opens) return;
        this.current = c;
        const detail = this.root.querySelector('#campaign-detail');
        detail.hidden = false;
        this.root.querySelector('#campaign-title').textContent = `campaign ${c.id}: ${c.name || c.kind}`;
        this.root.querySelector('#campaign-summary').textContent = summaryText(c);
        this.root.querySelector('#campaign-cancel').hidden = !(c.state === 'queued' || c.state === 'running');
        const parts = [];
        // an adaptive campaign's table is its report's, which its own view shows; its jobs (a
        // calibration runs hundreds) fold away
        const adaptive = ADAPTIVE_KINDS.includes(c.kind);
        if (c.jobs?.length) {
            const jobs = dataTable(['job', 'state', 'progress'],
                c.jobs.map((j) => [j.id, j.state, `${Math.round(100 * (j.state === 'done' ? 1 : j.progress || 0))} %`]));
            if (adaptive) {
                const wasOpen = this.root.querySelector('#campaign-jobs')?.open; // across polls
                parts.push(el('details', { id: 'campaign-jobs', open: wasOpen }, el('summary', {}, `jobs (${c.jobs.length})`), jobs));
            } else {
                parts.push(el('h3', {}, 'jobs'), jobs);
            }
        }
        if (c.table?.columns?.length && !adaptive) parts.push(el('h3', {}, 'table'), dataTable(c.table.columns, c.table.rows));
        const liq = c.liquefaction;
        if (liq) {
            parts.push(el('h3', {}, 'per amplitude'), dataTable(['amplitude q_cyc/(2p0)', 'runs', 'liquefied', 'mean N', 'min N', 'max N'],
                (liq.per_amplitude || []).map((a) => [a.amplitude, a.runs, a.liquefied, a.mean_N, a.min_N, a.max_N])));
            if (liq.regression) {
                const r = liq.regression;
                parts.push(el('p', { id: 'campaign-slope' }, `regression: slope ${fmt(r.slope)} per decade of N, intercept ${fmt(r.intercept)}, r² ${fmt(r.r2, 3)}`));
            } else if (liq.regression_note) {
                parts.push(el('p', { class: 'note' }, liq.regression_note));
            }
        }
        this.root.querySelector('#campaign-tables').replaceChildren(...parts);
        this.root.querySelector('#campaign-chart-box').hidden = !liq;
        this.root.querySelector('#campaign-png').hidden = !liq;
        if (liq) this.drawLiquefaction(liq);
        this.calibration.show(c.kind === 'calibration' ? c : null);
        this.sampleTarget.show(c.kind === 'sample_target' ? c : null);
    }

    /// The runs (liquefied: dots; finished without liquefying: triangles at the cycles they ran)
    /// and the service's regression, CSR = intercept + slope log10(N) (jobs/campaign.cpp).
    drawLiquefaction(liq) {
        const runs = liq.runs || [];
        const liquefied = runs.filter((r) => r.liquefied && r.N_liq > 0).map((r) => ({ x: r.N_liq, y: r.amplitude }));
        const cap = this.current.spec?.max_cycles;
        const runouts = runs.filter((r) => r.liquefied === false && (r.cycles_run ?? cap) > 0)
            .map((r) => ({ x: r.cycles_run ?? cap, y: r.amplitude }));
        const datasets = [{ key: 'liquefied', label: 'liquefied', points: liquefied, colour: colour(0), style: 'markers' }];
        if (runouts.length) datasets.push({ key: 'runouts', label: 'no liquefaction by max_cycles', points: runouts, colour: '#7f7f7f', style: 'markers', pointStyle: 'triangle' });
        let subtitle = '';
        const r = liq.regression;
        if (r && liquefied.length) {
            const xs = liquefied.map((p) => p.x);
            datasets.push({ key: 'regression', label: `regression: slope ${fmt(r.slope)}`, points: lineOver(r, Math.min(...xs), Math.max(...xs)), colour: colour(0), style: 'regression' });
            subtitle = `slope ${fmt(r.slope)} per decade of N (r² = ${fmt(r.r2, 3)})`;
        }
        this.chart.draw({ title: 'liquefaction curve', subtitle, xLabel: 'cycles to liquefaction N (log)', yLabel: 'CSR = q_cyc / (2 p0) [-]', xLog: true, datasets });
    }

    async cancel() {
        const c = this.current;
        if (!window.confirm(`Cancel campaign ${c.id} (${c.name || c.kind})? Its queued and running jobs stop.`)) return;
        await api.cancelCampaign(c.id);
        await this.refresh();
    }
}
