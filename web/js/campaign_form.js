// The campaign form (POST /api/campaigns): one kind at a time, its fields, JSON areas and presets
// from campaign_kinds.js (a liquefaction curve, a sweep, a sample target, a calibration; a
// calibration's states, references and parameters as rows, calibration_form.js; a sweep's rows
// as a table, sweep_form.js). A preset is
// always chosen, the quick run when a kind is picked, and the select shows which. Each edited
// field is checked by the service (dry run) and its problems stand beside it, as on the job
// form; a problem of a nested field (references[1].id) beside the cell holding it, else the
// nearest enclosing field.
import { api, ApiError } from './api.js';
import { el } from './dom.js';
import { CalibrationFields, calibrationField } from './calibration_form.js';
import { ADAPTIVE_KINDS, CAMPAIGN_KINDS, areaText, presetsOf } from './campaign_kinds.js';
import { SIGN_IN_FIRST, fieldRow, fieldValue, setPath } from './job_form.js';
import { SweepRows } from './sweep_form.js';

export class CampaignForm {
    /// `onQueued(id)` after a campaign was accepted.
    constructor(root, { onQueued }) {
        this.root = root;
        this.onQueued = onQueued;
        this.checks = 0;
        this.render('liquefaction_curve');
    }

    /// The form of `kind` filled with its preset number `presetIndex` (0: the quick run).
    render(kind, presetIndex = 0) {
        this.kind = kind;
        const def = CAMPAIGN_KINDS[kind];
        const presets = presetsOf(def), preset = presets[presetIndex];
        const kindSelect = el('select', { id: 'c-kind', onchange: (e) => this.render(e.target.value) },
            Object.entries(CAMPAIGN_KINDS).map(([v, k]) => el('option', { value: v, selected: v === kind }, k.label)));
        const presetSelect = presets.length > 1 ? el('select', { id: 'c-preset', 'aria-describedby': 'c-preset-note', onchange: (e) => this.render(kind, Number(e.target.value)) },
            presets.map((p, i) => el('option', { value: String(i), selected: i === presetIndex }, p.label))) : null;
        // a field whose spec default is a word (order: staged) shows it as its placeholder
        const row = (f) => fieldRow(f.path, f.placeholder ? { ...f, value: f.placeholder } : f, preset.values[f.path] ?? f.value, f.path, 'c-');
        const body = [...def.fields.map(row), ...(def.areas || []).map((a) => this.area(a, preset.values[a.path]))];
        this.extra = null;
        if (def.calibration) {
            this.extra = new CalibrationFields(preset.calibration, { onChange: () => this.check() });
            body.push(...this.extra.element(), el('fieldset', {}, el('legend', {}, "each evaluation's drained test"), ...def.test.map(row)));
        } else if (def.rows) {
            this.extra = new SweepRows(preset.values.rows ?? def.rows, { onChange: () => this.check() });
            body.push(...this.extra.element());
        }
        this.root.replaceChildren(el('form', {
            id: 'campaign-form', novalidate: true,
            onsubmit: (e) => { e.preventDefault(); this.submit(); },
            onchange: (e) => { if (e.target.matches('input, textarea, select:not(#c-kind, #c-preset)')) this.check(); },
        },
        el('h2', {}, 'new campaign'),
        el('div', { class: 'form-head' }, el('label', {}, 'kind ', kindSelect),
            presetSelect ? el('label', {}, 'preset ', presetSelect) : ''),
        presetSelect ? el('p', { class: 'note', id: 'c-preset-note' }, 'The preset fills every field; picking one again starts over from it.') : '',
        el('div', { class: 'problem general', id: 'c-problems', 'aria-live': 'polite' }),
        ...body,
        el('div', { class: 'form-actions' },
            el('button', { type: 'submit', id: 'c-submit' }, 'Start campaign'),
            el('button', { type: 'button', id: 'c-check', onclick: () => this.check() }, 'Check'),
            el('span', { class: 'note', id: 'c-status', 'aria-live': 'polite' }))));
        if (def.calibration) this.refreshReferences();
    }

    area(a, value) {
        const id = 'c-' + a.path;
        return el('div', { class: 'field wide', dataset: { path: a.path } },
            el('label', { for: id }, a.label),
            el('textarea', { id, name: a.path, rows: a.compact ? 2 : 4, spellcheck: 'false' }, areaText(a, value ?? a.value)),
            el('div', { class: 'problem', id: id + '-problem', 'aria-live': 'polite' }));
    }

    /// The stored references a calibration can fit, again (after an upload, on the tab).
    async refreshReferences() {
        await this.extra?.refreshReferences?.();
    }

    spec() {
        const spec = { kind: this.kind };
        // the calibration's and the sweep's cells have no name: their part of the spec is built by this.extra
        for (const input of this.root.querySelectorAll('input[type=text][name], textarea[name]')) {
            const text = input.value.trim();
            if (text === '') continue;
            if (input.tagName === 'TEXTAREA') {
                try { setPath(spec, input.name, JSON.parse(text)); } catch { setPath(spec, input.name, text); }
            } else {
                setPath(spec, input.name, fieldValue(input));
            }
        }
        this.extra?.fill(spec);
        return spec;
    }

    clearProblems() {
        for (const f of this.root.querySelectorAll('.field.invalid')) {
            f.classList.remove('invalid');
            const input = f.querySelector('input, textarea, select');
            input?.removeAttribute('aria-invalid');
            input?.removeAttribute('aria-describedby');
        }
        for (const p of this.root.querySelectorAll('.problem')) p.replaceChildren();
    }

    /// The field a problem's path names, else the nearest enclosing one: "references[1].state",
    /// then "references[1]", then "references" (each also without its indices: "amplitudes[2]"
    /// -> amplitudes).
    rowFor(field) {
        let path = field;
        while (path) {
            for (const p of new Set([path, path.replace(/\[\d+\]/g, '')])) {
                const row = this.root.querySelector(`.field[data-path="${CSS.escape(p)}"]`);
                if (row && !row.closest('[hidden]')) return row;
            }
            const shorter = path.replace(/(\.[^.[\]]*|\[\d+\])$/, '');
            path = shorter === path ? '' : shorter;
        }
        return null;
    }

    showProblems(problems) {
        for (const p of problems) {
            const field = calibrationField(p.field || '');
            const row = this.rowFor(field);
            const target = row ? row.querySelector('.problem') : this.root.querySelector('#c-problems');
            // a strain field's message speaks of the fraction the service received
            const input = row?.querySelector('input, textarea, select');
            const percent = input?.dataset.percent ? ' (as a fraction; the field is in %)' : '';
            target.append(el('div', {}, (row && row.dataset.path === field ? p.message : `${p.field}: ${p.message}`) + percent));
            if (row) row.classList.add('invalid');
            if (input) {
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
            // an adaptive campaign plans one batch at a time: its count is the first batch's
            status.textContent = ADAPTIVE_KINDS.includes(this.kind) ? `valid: a first batch of ${res.jobs} jobs` : `valid: ${res.jobs} jobs`;
        } catch (e) {
            if (asked !== this.checks) return;
            if (e instanceof ApiError && e.status === 401) { status.textContent = SIGN_IN_FIRST; return; }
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
            if (e instanceof ApiError && e.status === 401) { status.textContent = SIGN_IN_FIRST; return; }
            if (!(e instanceof ApiError) || !e.problems.length) throw e;
            status.textContent = e.message;
            this.showProblems(e.problems);
            this.root.querySelector('.field.invalid input, .field.invalid textarea, .field.invalid select')?.focus();
        }
    }
}
