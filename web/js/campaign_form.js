// Campaign forms (POST /api/campaigns): a liquefaction curve (a sample per seed, a cyclic
// undrained test per amplitude on each; the paper's preset fills them) and a sweep (a base spec
// and rows of overrides). Each edited field is checked by the service (dry run) and its problems
// stand beside it, as on the job form.
import { api, ApiError } from './api.js';
import { el } from './dom.js';
import { fieldRow, fieldValue, setPath } from './job_form.js';

const LIQ_FIELDS = [
    { path: 'name', label: 'name', unit: '', value: '' },
    { path: 'sample.generate.spheres', label: 'spheres', unit: '', value: 1000 },
    { path: 'sample.generate.target_porosity', label: 'target porosity n_t', unit: '-', value: 0.46, help: 'generation step 1 (section 4.1): lower is denser' },
    { path: 'sample.generate.adhesion_kPa', label: 'adhesion σ_A (steps 1-2)', unit: 'kPa', value: 3000, help: 'a temporary adhesion that holds a loose structure while it forms' },
    { path: 'sample.generate.p0_kPa', label: 'confining p0', unit: 'kPa', value: 300 },
    { path: 'sample.generate.numerics.inertial_number', label: 'generation inertial number', unit: '-', value: 0.01 },
    { path: 'sample.generate.numerics.density_scale', label: 'generation density scale', unit: '-', value: 100, help: 'mass scaling: larger steps, keep I small' },
    { path: 'seeds', label: 'seeds (a sample each)', unit: 'list', value: '1', list: true },
    { path: 'amplitudes', label: 'amplitudes CSR = q_cyc/(2 p0)', unit: 'list', value: '0.2, 0.25, 0.3', list: true, help: 'one cyclic undrained test per amplitude on each sample' },
    { path: 'max_cycles', label: 'max cycles', unit: '', value: 100 },
    { path: 'test.numerics.inertial_number', label: 'test inertial number', unit: '-', value: 0.005 },
    { path: 'test.numerics.density_scale', label: 'test density scale', unit: '-', value: 100 },
];

/// The paper's liquefaction curve (section 6.3, Fig. 15): the loose Hostun RF sample of Table 1
/// at p0 = 300 kPa, amplitudes from a few cycles to some tens of cycles to liquefaction.
const PAPER_PRESET = {
    'sample.generate.target_porosity': 0.46, 'sample.generate.adhesion_kPa': 3000, 'sample.generate.p0_kPa': 300,
    'amplitudes': '0.15, 0.2, 0.25, 0.3', 'seeds': '1, 2', 'max_cycles': 100, 'name': "Fig. 15: loose Hostun RF",
};

export class CampaignForm {
    /// `onQueued(id)` after a campaign was accepted.
    constructor(root, { onQueued }) {
        this.root = root;
        this.onQueued = onQueued;
        this.checks = 0;
        this.render('liquefaction_curve');
    }

    render(kind) {
        this.kind = kind;
        const kindSelect = el('select', { id: 'c-kind', onchange: (e) => this.render(e.target.value) },
            [['liquefaction_curve', 'liquefaction curve'], ['sweep', 'sweep']].map(([v, t]) => el('option', { value: v, selected: v === kind }, t)));
        const body = kind === 'sweep'
            ? [fieldRow('name', { label: 'name', unit: '' }, '', 'name', 'c-'),
                this.area('base', 'base job spec (JSON)', JSON.stringify({ kind: 'drained', sample: { job: 1 }, axial_strain_max: 0.02 }, null, 1)),
                this.area('rows', 'rows of overrides (JSON list)', JSON.stringify([{ 'contact.mu_max': 0.5 }, { 'contact.mu_max': 0.8 }]))]
            : LIQ_FIELDS.map((f) => fieldRow(f.path, f, f.value, f.path, 'c-'));
        this.root.replaceChildren(el('form', {
            id: 'campaign-form', novalidate: true,
            onsubmit: (e) => { e.preventDefault(); this.submit(); },
            onchange: (e) => { if (e.target.matches('input[type=text], textarea')) this.check(); },
        },
        el('h2', {}, 'new campaign'),
        el('div', { class: 'form-head' }, el('label', {}, 'kind ', kindSelect),
            kind === 'liquefaction_curve' ? el('button', { type: 'button', class: 'small', id: 'c-preset', onclick: () => this.preset() }, "the paper's preset (Fig. 15)") : ''),
        el('div', { class: 'problem general', id: 'c-problems', 'aria-live': 'polite' }),
        ...body,
        el('div', { class: 'form-actions' },
            el('button', { type: 'submit', id: 'c-submit' }, 'Start campaign'),
            el('button', { type: 'button', id: 'c-check', onclick: () => this.check() }, 'Check'),
            el('span', { class: 'note', id: 'c-status', 'aria-live': 'polite' }))));
    }

    area(path, label, value) {
        const id = 'c-' + path;
        return el('div', { class: 'field wide', dataset: { path } },
            el('label', { for: id }, label),
            el('textarea', { id, name: path, rows: 3, spellcheck: 'false' }, value),
            el('div', { class: 'problem', id: id + '-problem', 'aria-live': 'polite' }));
    }

    preset() {
        for (const [path, v] of Object.entries(PAPER_PRESET)) {
            const input = this.root.querySelector(`[name="${path}"]`);
            if (input) input.value = v;
        }
        this.check();
    }

    spec() {
        const spec = { kind: this.kind };
        for (const input of this.root.querySelectorAll('input[type=text], textarea')) {
            const text = input.value.trim();
            if (text === '') continue;
            if (input.tagName === 'TEXTAREA') {
                try { setPath(spec, input.name, JSON.parse(text)); } catch { setPath(spec, input.name, text); }
            } else {
                setPath(spec, input.name, fieldValue(input));
            }
        }
        return spec;
    }

    clearProblems() {
        for (const f of this.root.querySelectorAll('.field.invalid')) {
            f.classList.remove('invalid');
            f.querySelector('input, textarea')?.removeAttribute('aria-invalid');
        }
        for (const p of this.root.querySelectorAll('.problem')) p.replaceChildren();
    }

    /// Each problem beside the field its path starts with ("amplitudes[2]" -> amplitudes).
    showProblems(problems) {
        for (const p of problems) {
            let path = (p.field || '').replace(/\[\d+\]/g, ''), row = null;
            while (path && !(row = this.root.querySelector(`.field[data-path="${CSS.escape(path)}"]`)))
                path = path.includes('.') ? path.slice(0, path.lastIndexOf('.')) : '';
            const target = row ? row.querySelector('.problem') : this.root.querySelector('#c-problems');
            target.append(el('div', {}, row && path === p.field ? p.message : `${p.field}: ${p.message}`));
            if (row) {
                row.classList.add('invalid');
                const input = row.querySelector('input, textarea');
                input.setAttribute('aria-invalid', 'true');
                input.setAttribute('aria-describedby', target.id);
            }
        }
    }

    async check() {
        const status = this.root.querySelector('#c-status');
        const asked = ++this.checks;
        try {
            const res = await api.checkCampaign(this.spec());
            if (asked !== this.checks) return;
            this.clearProblems();
            status.textContent = `valid: ${res.jobs} jobs`;
        } catch (e) {
            if (asked !== this.checks) return;
            if (!(e instanceof ApiError) || !e.problems.length) throw e;
            this.clearProblems();
            status.textContent = e.message;
            this.showProblems(e.problems);
        }
    }

    async submit() {
        const status = this.root.querySelector('#c-status');
        ++this.checks;
        this.clearProblems();
        try {
            const res = await api.submitCampaign(this.spec());
            status.textContent = `campaign ${res.id} queued (${res.jobs.length} jobs)`;
            this.onQueued(res.id);
        } catch (e) {
            if (!(e instanceof ApiError) || !e.problems.length) throw e;
            status.textContent = e.message;
            this.showProblems(e.problems);
            this.root.querySelector('.field.invalid input, .field.invalid textarea')?.focus();
        }
    }
}
