// The job list: state, progress and ETA of the latest jobs, polled while any is queued or
// running; cancel, result links, and "plot" (to the curve viewer) per job.
import { api } from './api.js';
import { duration, el, fmt } from './dom.js';

const ACTIVE_POLL_MS = 1000; // workers write progress at most once a second
const IDLE_POLL_MS = 5000;
const PAGE = 50;

export class JobList {
    /// `onPlot(id)` opens a job in the curve viewer.
    constructor(root, { onPlot }) {
        this.root = root;
        this.onPlot = onPlot;
        this.timer = null;
        this.root.replaceChildren(
            el('table', { class: 'jobs' },
                el('thead', {}, el('tr', {}, ['job', 'kind', 'name', 'state', 'progress', 'ETA', 'stage', ''].map((h) => el('th', {}, h)))),
                el('tbody', { id: 'job-rows' })),
            el('p', { class: 'note', id: 'jobs-total' }));
    }

    start() { this.refresh(); }

    schedule(ms) {
        clearTimeout(this.timer);
        this.timer = setTimeout(() => this.refresh(), ms);
    }

    async refresh() {
        clearTimeout(this.timer);
        try {
            const page = await api.listJobs(`?order=desc&limit=${PAGE}`);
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
        this.root.querySelector('#jobs-total').textContent =
            page.total > page.jobs.length ? `the latest ${page.jobs.length} of ${page.total} jobs` : `${page.total} job${page.total === 1 ? '' : 's'}`;
    }

    row(j) {
        const pct = Math.round(100 * (j.state === 'done' ? 1 : j.progress));
        const running = j.state === 'running' || j.state === 'queued';
        const actions = [];
        if (running && !j.cancel_requested)
            actions.push(el('button', { class: 'small', 'data-action': 'cancel', onclick: () => this.cancel(j.id) }, 'cancel'));
        // a running job's curves so far are plotted live (the viewer polls until it is done)
        if (j.kind !== 'generate' && (j.state === 'done' || j.state === 'running'))
            actions.push(el('button', { class: 'small primary', 'data-action': 'plot', onclick: () => this.onPlot(j.id) }, j.state === 'done' ? 'plot' : 'watch'));
        if (j.state === 'done') {
            // a generation job has no test series to plot; its CSV is the generation's
            const series = j.kind === 'generate' ? 'generation' : 'main';
            actions.push(el('a', { href: `/api/jobs/${j.id}/series?name=${series}&format=csv`, download: `job-${j.id}-${series}.csv` }, 'CSV'));
        }
        actions.push(el('a', { href: `/api/jobs/${j.id}`, target: '_blank' }, 'JSON'));
        return el('tr', { dataset: { job: j.id, state: j.state } },
            el('td', {}, String(j.id)),
            el('td', {}, j.kind, j.campaign_id ? el('span', { class: 'note' }, ` (campaign ${j.campaign_id})`) : ''),
            el('td', {}, j.name || ''),
            el('td', {}, el('span', { class: 'state ' + j.state }, j.cancel_requested && running ? 'cancelling' : j.state),
                j.error ? el('div', { class: 'job-error' }, j.error) : ''),
            el('td', {}, el('div', { class: 'bar', title: fmt(100 * j.progress, 3) + ' %' },
                el('div', { class: 'fill ' + j.state, style: `width:${pct}%` })), el('span', { class: 'pct' }, pct + ' %')),
            el('td', {}, j.state === 'running' ? duration(j.eta_s) : ''),
            el('td', {}, running ? j.stage || '' : ''), // a finished job keeps its last stage
            el('td', { class: 'actions' }, actions));
    }

    async cancel(id) {
        await api.cancelJob(id);
        this.refresh();
    }
}
