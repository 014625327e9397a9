// The job panel of the Run tab: a job opened from the job list, in words and numbers. Its
// state (a failed or cancelled job's reason as the job row says it), its summary with names and
// units (job_summary.js), the spec as the service stored it, and a column plotter over its
// series. A queued or running job is polled until it ends, so that its outcome appears here.
import { api, ApiError } from './api.js';
import { ColumnPlotter } from './column_plotter.js';
import { duration, el, fmt } from './dom.js';
import { hasSnapshot } from './sample_view.js';
import { failureText, summaryGroups } from './job_summary.js';

const POLL_MS = 1500;

/// What the job is doing, or how it ended, in a sentence.
function stateText(job) {
    if (job.state === 'failed' || job.state === 'cancelled') return failureText(job);
    if (job.state === 'queued') return job.cancel_requested ? 'Queued; its cancellation was asked for.' : 'Queued: waiting for a worker (or for the job that makes its sample).';
    if (job.state === 'running') {
        const eta = job.eta_s === null || job.eta_s === undefined ? '' : `, about ${duration(job.eta_s)} left`;
        return `Running${job.stage ? ` (${job.stage})` : ''}: ${fmt(100 * job.progress, 3)} % done${eta}.`;
    }
    const took = job.started_ms && job.finished_ms ? ` in ${duration((job.finished_ms - job.started_ms) / 1000)}` : '';
    return `Done${took}.`;
}

/// One group of summary rows as a table: quantity, value, unit.
function summaryTable(group) {
    return el('table', { class: 'kv job-summary', dataset: { group: group.title } },
        el('caption', {}, group.title),
        el('tbody', {}, group.rows.map((r) => el('tr', { dataset: { key: r.key } },
            el('th', { scope: 'row' }, r.name),
            // a number stays on one line; words (how a test liquefied) wrap on a phone
            el('td', r.value === undefined ? { class: 'num words' } : { class: 'num', dataset: { value: String(r.value) } }, r.text),
            el('td', { class: 'unit' }, r.unit)))));
}

export class JobPanel {
    /// `actions` are the job list's: {onPlot, onFigures, onSample}(id) open the job elsewhere.
    constructor(root, actions) {
        this.root = root;
        this.actions = actions;
        this.id = null;
        this.timer = null;
        this.lastState = '';
        this.plotBox = el('section', { id: 'jp-plotter', 'aria-labelledby': 'jp-plot-title' });
        root.replaceChildren(
            el('div', { class: 'panel-head' },
                el('h2', { id: 'jp-title', tabindex: '-1' }, 'job'),
                el('span', { id: 'jp-links', class: 'panel-links' }),
                el('button', { type: 'button', class: 'link', id: 'jp-close', title: 'close', 'aria-label': 'close the job panel', onclick: () => this.close() }, '×')),
            el('p', { id: 'jp-state', role: 'status' }),
            el('div', { id: 'jp-summary', class: 'job-summary-groups' }),
            el('details', { id: 'jp-spec' },
                el('summary', {}, 'the spec as the service stored it (defaults filled in)'),
                el('pre', { id: 'jp-spec-text', tabindex: '0', 'aria-label': 'the job spec, JSON' })),
            el('h3', { id: 'jp-plot-title' }, 'plot any two columns'),
            this.plotBox);
        this.plotter = new ColumnPlotter(this.plotBox, 'jp');
        root.hidden = true;
    }

    /// Shows job `id` (moving the focus to the panel, so that a keyboard user lands on it).
    async open(id) {
        this.id = id;
        this.lastState = '';
        this.root.hidden = false;
        this.root.dispatchEvent(new CustomEvent('panel', { bubbles: true, detail: { open: true } }));
        this.root.querySelector('#jp-title').textContent = `job ${id}`;
        await this.refresh();
        this.root.querySelector('#jp-title').focus({ preventScroll: true });
        this.root.scrollIntoView({ block: 'nearest' });
    }

    close() {
        clearTimeout(this.timer);
        this.id = null;
        this.root.hidden = true;
        this.root.dispatchEvent(new CustomEvent('panel', { bubbles: true, detail: { open: false } }));
    }

    async refresh() {
        clearTimeout(this.timer);
        const id = this.id;
        if (id === null) return;
        let job;
        try {
            job = await api.job(id);
        } catch (e) {
            if (!(e instanceof ApiError && e.status === 404)) throw e;
            this.root.querySelector('#jp-state').textContent = `There is no job ${id} in this service's database.`;
            return;
        }
        if (id !== this.id) return; // another job was opened meanwhile
        this.render(job);
        if (job.state === 'queued' || job.state === 'running') this.timer = setTimeout(() => this.refresh(), POLL_MS);
    }

    render(job) {
        this.root.dataset.job = String(job.id);
        this.root.dataset.state = job.state;
        this.root.querySelector('#jp-title').textContent = `job ${job.id}: ${job.kind}${job.name ? ` · ${job.name}` : ''}`;
        const state = this.root.querySelector('#jp-state');
        state.className = 'job-state-text ' + job.state;
        state.textContent = stateText(job);
        this.renderLinks(job);
        const groups = summaryGroups(job);
        this.root.querySelector('#jp-summary').replaceChildren(...(groups.length ? groups.map(summaryTable)
            : [el('p', { class: 'note' }, job.state === 'done' ? 'The job left no summary.' : 'No summary: the job has not finished.')]));
        this.root.querySelector('#jp-spec-text').textContent = JSON.stringify(job.spec, null, 2);
        // the plotter is redrawn when the job's rows may have changed, not on every poll
        const hasSeries = (job.series || []).length > 0;
        this.root.querySelector('#jp-plot-title').hidden = !hasSeries;
        this.plotBox.hidden = !hasSeries;
        if (hasSeries && (job.state !== this.lastState || job.state === 'running')) this.plotter.show(job);
        this.lastState = job.state;
    }

    /// The job's other views, as the job list offers them.
    renderLinks(job) {
        const links = [];
        const button = (what, label, on) => el('button', { type: 'button', class: 'small', dataset: { action: what }, onclick: () => on(job.id) }, label);
        if (job.kind !== 'generate' && job.state === 'done') links.push(button('plot', 'curves', this.actions.onPlot), button('figures', 'figures', this.actions.onFigures));
        if (hasSnapshot(job)) links.push(button('sample', '3D', this.actions.onSample));
        this.root.querySelector('#jp-links').replaceChildren(...links);
    }
}
