// The job list: state, progress and ETA of the latest jobs, polled while any is queued or
// running; each finished job's key result (q_peak, N_liq), its start and duration; cancel (after
// a confirmation), result links, "details" (the job panel), "plot" (curve viewer), "figures"
// and "3D" per job. A filter
// by campaign, kind and state asks the service for those jobs only.
import { api } from './api.js';
import { duration, el, fmt } from './dom.js';
import { hasSnapshot } from './sample_view.js';

const ACTIVE_POLL_MS = 1000; // workers write progress at most once a second
const IDLE_POLL_MS = 5000;
const PAGE = 50;
const KINDS = ['generate', 'drained', 'undrained', 'q_constant', 'cyclic_undrained', 'proportional', 'circular', 'program'];
const STATES = ['queued', 'running', 'done', 'failed', 'cancelled'];

/// A program's, from its last stage (job_summary.js shows them all): N_liq of a cycling stage,
/// K0 of an oedometric one, tau / sigma_v' of a shear.
function programResult(s) {
    const last = Object.values(s.stages || {}).sort((a, b) => a.index - b.index).at(-1);
    if (!last) return '';
    if ('N_liq' in last) return last.N_liq === null ? `no liquefaction in ${fmt(last.cycles)} cycles` : `N_liq ${fmt(last.N_liq)}`;
    if (last.K0 !== undefined) return `K0 ${fmt(last.K0, 3)}`;
    if (last.gamma12) return `τ/σ'v ${fmt(last.tau12_over_s11, 3)}`;
    return '';
}

/// The one number a researcher looks for first in a job's summary.
export function keyResult(kind, s) {
    if (!s) return '';
    if (kind === 'cyclic_undrained') {
        if (s.liquefied) return `N_liq ${fmt(s.N_liq)}`;
        if (s.liquefied === false) return `no liquefaction in ${fmt(s.cycles_run)} cycles`;
        return '';
    }
    if (kind === 'program') return programResult(s);
    if (kind === 'generate') return s.n0 !== undefined ? `n0 ${fmt(s.n0, 3)}, z ${fmt(s.z0, 3)}` : '';
    return s.q_peak_kPa !== undefined ? `q_peak ${fmt(s.q_peak_kPa)} kPa` : '';
}

function clock(ms) {
    if (!ms) return '–';
    const d = new Date(ms);
    return d.toLocaleTimeString([], { hour: '2-digit', minute: '2-digit', second: '2-digit' });
}

export class JobList {
    /// `onOpen(id)` shows a job in the job panel; `onPlot(id)`, `onFigures(id)`, `onSample(id)`
    /// open it in the other tabs.
    constructor(root, { onOpen, onPlot, onFigures, onSample }) {
        this.root = root;
        this.onOpen = onOpen;
        this.onPlot = onPlot;
        this.onFigures = onFigures;
        this.onSample = onSample;
        this.timer = null;
        this.summaries = new Map(); // id -> summary of a done job (it no longer changes)
        this.filter = { campaign: '', kind: '', state: '' };
        this.root.replaceChildren(
            this.filterForm(),
            el('table', { class: 'jobs' },
                el('caption', { class: 'visually-hidden' }, 'the latest jobs'),
                el('thead', {}, el('tr', {}, ['job', 'kind', 'name', 'state', 'progress', 'ETA', 'stage', 'result', 'started', 'took', ''].map((h) => el('th', { scope: 'col' }, h || el('span', { class: 'visually-hidden' }, 'actions'))))),
                el('tbody', { id: 'job-rows' })),
            el('p', { class: 'note', id: 'jobs-total' }));
    }

    start() { this.refresh(); }

    /// Campaign (id), kind and state: empty is any.
    filterForm() {
        const apply = () => {
            const f = this.root.querySelector('.job-filter');
            const campaign = f.querySelector('#jf-campaign').value.trim();
            this.filter = { campaign: /^\d+$/.test(campaign) ? campaign : '', kind: f.querySelector('#jf-kind').value, state: f.querySelector('#jf-state').value };
            this.refresh();
        };
        const select = (id, label, values) => el('label', { for: id }, label + ' ',
            el('select', { id, onchange: apply }, el('option', { value: '' }, 'any'), values.map((v) => el('option', { value: v }, v))));
        return el('form', { class: 'job-filter', 'aria-label': 'filter the jobs', onsubmit: (e) => { e.preventDefault(); apply(); } },
            el('label', { for: 'jf-campaign' }, 'campaign '),
            el('input', { id: 'jf-campaign', type: 'text', inputmode: 'numeric', size: 4, placeholder: 'any', onchange: apply }),
            select('jf-kind', 'kind', KINDS), select('jf-state', 'state', STATES));
    }

    query() {
        const q = new URLSearchParams({ order: 'desc', limit: String(PAGE) });
        for (const [k, v] of Object.entries(this.filter)) if (v) q.set(k, v);
        return '?' + q.toString();
    }

    schedule(ms) {
        clearTimeout(this.timer);
        this.timer = setTimeout(() => this.refresh(), ms);
    }

    async refresh() {
        clearTimeout(this.timer);
        try {
            const page = await api.listJobs(this.query());
            for (const j of page.jobs)
                if (j.state === 'done' && !this.summaries.has(j.id)) this.summaries.set(j.id, (await api.job(j.id)).summary);
            this.show(page);
            const active = page.jobs.some((j) => j.state === 'queued' || j.state === 'running');
            this.schedule(active ? ACTIVE_POLL_MS : IDLE_POLL_MS);
        } catch (e) {
            this.schedule(IDLE_POLL_MS);
            throw e;
        }
    }

    show(page) {
        const rows = page.jobs.map((j) => this.row(j));
        this.root.querySelector('#job-rows').replaceChildren(...rows);
        const filtered = Object.values(this.filter).some(Boolean) ? ' (filtered)' : '';
        this.root.querySelector('#jobs-total').textContent =
            (page.total > page.jobs.length ? `the latest ${page.jobs.length} of ${page.total} jobs` : `${page.total} job${page.total === 1 ? '' : 's'}`) + filtered;
    }

    row(j) {
        const pct = Math.round(100 * (j.state === 'done' ? 1 : j.progress));
        const running = j.state === 'running' || j.state === 'queued';
        const actions = [el('button', { class: 'small', 'data-action': 'open', 'aria-label': `details of job ${j.id}`, onclick: () => this.onOpen(j.id) }, 'details')];
        if (running && !j.cancel_requested)
            actions.push(el('button', { class: 'small', 'data-action': 'cancel', onclick: () => this.cancel(j) }, 'cancel'));
        // a running job's curves so far are plotted live (the viewer polls until it is done)
        if (j.kind !== 'generate' && (j.state === 'done' || j.state === 'running'))
            actions.push(el('button', { class: 'small primary', 'data-action': 'plot', onclick: () => this.onPlot(j.id) }, j.state === 'done' ? 'plot' : 'watch'));
        if (j.kind !== 'generate' && j.state === 'done')
            actions.push(el('button', { class: 'small', 'data-action': 'figures', onclick: () => this.onFigures(j.id) }, 'figures'));
        if (hasSnapshot(j))
            actions.push(el('button', { class: 'small', 'data-action': 'sample', onclick: () => this.onSample(j.id) }, '3D'));
        if (j.state === 'done') {
            // a generation job has no test series to plot; its CSV is the generation's
            const series = j.kind === 'generate' ? 'generation' : 'main';
            actions.push(el('a', { href: `/api/jobs/${j.id}/series?name=${series}&format=csv`, download: `job-${j.id}-${series}.csv` }, 'CSV'));
        }
        actions.push(el('a', { href: `/api/jobs/${j.id}`, target: '_blank' }, 'JSON'));
        const took = j.started_ms ? ((j.finished_ms || Date.now()) - j.started_ms) / 1000 : null;
        return el('tr', { dataset: { job: j.id, state: j.state } },
            el('td', { 'data-label': 'job' }, String(j.id)),
            el('td', { 'data-label': 'kind' }, j.kind, j.campaign_id ? el('span', { class: 'note' }, ` (campaign ${j.campaign_id})`) : ''),
            el('td', { 'data-label': 'name', class: 'job-name' }, j.name || ''),
            el('td', { 'data-label': 'state' }, el('span', { class: 'state ' + j.state }, j.cancel_requested && running ? 'cancelling' : j.state),
                j.error ? el('div', { class: 'job-error' }, j.error) : ''),
            el('td', { 'data-label': 'progress', class: 'nowrap' }, el('div', { class: 'bar', role: 'progressbar', 'aria-label': `job ${j.id} progress`, 'aria-valuenow': String(pct), 'aria-valuemin': '0', 'aria-valuemax': '100', title: fmt(100 * j.progress, 3) + ' %' },
                el('div', { class: 'fill ' + j.state, style: `width:${pct}%` })), el('span', { class: 'pct' }, pct + ' %')),
            el('td', { 'data-label': 'ETA', class: 'nowrap eta' }, j.state === 'running' ? (j.eta_s === null || j.eta_s === undefined ? 'estimating…' : duration(j.eta_s)) : ''),
            el('td', { 'data-label': 'stage', class: 'stage' }, running ? j.stage || '' : ''), // a finished job keeps its last stage
            // a long result is cut with an ellipsis (the actions after it stay in view), whole on hover
            el('td', { 'data-label': 'result', class: 'result', title: keyResult(j.kind, this.summaries.get(j.id)) || null }, keyResult(j.kind, this.summaries.get(j.id))),
            el('td', { 'data-label': 'started', class: 'nowrap' }, clock(j.started_ms)),
            el('td', { 'data-label': 'took', class: 'nowrap' }, took === null ? '–' : duration(took)),
            el('td', { class: 'actions' }, actions));
    }

    async cancel(j) {
        if (!window.confirm(`Cancel job ${j.id}${j.name ? ` (${j.name})` : ''}? Its work so far is dropped.`)) return;
        await api.cancelJob(j.id);
        this.refresh();
    }
}
