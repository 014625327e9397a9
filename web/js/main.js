// The page: six tabs (run, curves, figures, sample, references, campaigns) over the REST API of
// `vsl serve`.
// Whatever goes wrong that no view explains beside a field lands in the error banner.
import { api, ApiError } from './api.js';
import { probeSession } from './auth.js';
import { CampaignsView } from './campaigns_view.js';
import { CurveViewer } from './curve_viewer.js';
import { FiguresView } from './figures_view.js';
import { clearError, showError } from './dom.js';
import { JobForm } from './job_form.js';
import { JobList } from './job_list.js';
import { JobPanel } from './job_panel.js';
import { ReferencesView } from './references_view.js';
import { SampleView } from './sample_view.js';

const TABS = ['run', 'curves', 'figures', 'sample', 'references', 'campaigns'];

window.addEventListener('error', (e) => showError(e.message));
window.addEventListener('unhandledrejection', (e) => {
    // a 401 is not an error of the page: it shows the sign-in box (auth.js) instead
    if (e.reason instanceof ApiError && e.reason.status === 401) { e.preventDefault(); return; }
    showError(e.reason?.message || String(e.reason));
});

if (!window.Chart) showError('Chart.js is missing from web/vendor/: run scripts/build.sh (it installs it from npm)');

function showTab(name) {
    if (!TABS.includes(name)) name = 'run';
    clearError(); // a banner is about what went wrong on the tab it was raised on

    for (const t of TABS) {
        document.getElementById('tab-' + t).hidden = t !== name;
        const b = document.querySelector(`nav [data-tab="${t}"]`);
        b.classList.toggle('active', t === name);
        b.setAttribute('aria-selected', String(t === name));
        b.tabIndex = t === name ? 0 : -1;
    }
    if (location.hash !== '#' + name) history.replaceState(null, '', '#' + name);
    onTab[name]?.();
}

const viewer = new CurveViewer(document.getElementById('tab-curves'));
const figures = new FiguresView(document.getElementById('tab-figures'));
const sample = new SampleView(document.getElementById('tab-sample'));
const openIn = {
    onPlot: (id) => { showTab('curves'); viewer.addJob(id); },
    onFigures: (id) => { showTab('figures'); figures.show([id]); },
    onSample: (id) => { showTab('sample'); sample.load(id); },
};
const panel = new JobPanel(document.getElementById('job-panel'), openIn);
// the job list sticks to the window beside the long form, but not with the panel under it
document.getElementById('job-panel').addEventListener('panel', (e) => document.querySelector('.run-side').classList.toggle('panel-open', e.detail.open));
const jobList = new JobList(document.getElementById('job-list'), { onOpen: (id) => { showTab('run'); panel.open(id); }, ...openIn });
new JobForm(document.getElementById('job-form-box'), { onQueued: () => jobList.refresh() });
const references = new ReferencesView(document.getElementById('tab-references'), {
    onChange: () => { viewer.refreshReferences(); campaigns.form.refreshReferences(); },
});
const campaigns = new CampaignsView(document.getElementById('tab-campaigns'), {
    onPlotJobs: (ids) => { showTab('curves'); ids.forEach((id) => viewer.addJob(id)); },
    onLiquefaction: (ids) => { showTab('curves'); viewer.openLiquefaction(ids); },
});
const onTab = {
    curves: () => viewer.refreshReferences().then(() => viewer.redraw()),
    references: () => references.refresh(),
    campaigns: () => { campaigns.refresh(); campaigns.form.refreshReferences(); },
};

for (const b of document.querySelectorAll('nav [data-tab]')) b.addEventListener('click', () => showTab(b.dataset.tab));
// the tab list's keys (WAI-ARIA tabs pattern): arrows move between the tabs
document.querySelector('nav').addEventListener('keydown', (e) => {
    if (e.key !== 'ArrowRight' && e.key !== 'ArrowLeft') return;
    const i = TABS.indexOf(location.hash.slice(1)), next = TABS[(i + (e.key === 'ArrowRight' ? 1 : TABS.length - 1)) % TABS.length];
    showTab(next);
    document.querySelector(`nav [data-tab="${next}"]`).focus();
});
document.getElementById('error-close').addEventListener('click', clearError);
window.addEventListener('hashchange', () => showTab(location.hash.slice(1)));

async function showHealth() {
    const h = await api.health();
    const w = h.workers;
    document.getElementById('health').textContent =
        `${h.jobs.running} running · ${h.jobs.queued} queued${w ? ` · ${w.alive} of ${w.configured} workers` : ''}`;
}

probeSession(document.getElementById('signin'));
jobList.start();
showTab(location.hash.slice(1));
showHealth();
setInterval(showHealth, 5000);
