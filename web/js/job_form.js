// The job form: every kind's fields (spec_fields.js), pre-filled with Table 1 and a preset, sent
// to POST /api/jobs as is. The service's problems come back per field and are shown beside it.
import { api, ApiError } from './api.js';
import { session } from './auth.js';
import { el } from './dom.js';
import {
    GENERATION_FIELDS, NUMERICS_FIELDS, PRESETS, SNAPSHOTS_FIELD, TABLE1_CONTACT, TEST_FIELDS, TEST_KINDS,
} from './spec_fields.js';
import { CUSTOM_STAGES, EXAMPLE_STAGES, PROGRAM_PRESETS, STAGES_FIELD } from './program_fields.js';

// Pre-filled numerics. The test's rate is quasi-static as the field's help defines it (I below
// 1e-3), and its records are enough for the first 1 % of a 20 % test to be a curve (50 rows per
// 1 % of strain; the spec's default, 400, gives 20). The generation's rate is the slowest rung
// whose samples no longer change (docs/protocol/generation_rate.md: at 0.01 the dense 2C/N was
// 3.0 against 4.4 converged).
const GENERATION_NUMERICS_PREFILL = { inertial_number: 3e-4, density_scale: 100 };
const TEST_NUMERICS_PREFILL = { inertial_number: 5e-4, records: 1000 };

// The kinds the form offers: the fixed ones, then a loading program (program_fields.js).
const KINDS = ['generate', ...TEST_KINDS, 'program'];
// The value-holding controls of the form (a preset's choices are selects, stages a textarea).
const CONTROLS = 'input[type=text], select[data-keep], textarea';
// The control of a field row, the one its problem describes.
const FIELD_CONTROL = 'input, select, textarea';

// What a 401 means to a person at the form (auth.js shows the sign-in box).
export const SIGN_IN_FIRST = 'not sent: this service runs nothing until you sign in (the box at the top)';

/// Where the generation fields sit: beside "kind" for a generation job, else in sample.generate.
function generationPrefix(kind) {
    return kind === 'generate' ? '' : 'sample.generate.';
}

/// One labelled input; its placeholder is the spec's default, which an empty field gets (styled
/// apart from typed values), or "required" for a field the form will not send empty. `keep`
/// names its value across kinds: the path it has in a test's spec (a generation job has the
/// same generation fields one level up).
export function fieldRow(path, f, value, keep = path, prefix = 'f-') {
    const id = prefix + path.replace(/\W/g, '-');
    const help = f.help ? el('div', { class: 'help note', id: id + '-help', hidden: true }, f.help) : null;
    return el('div', { class: 'field', dataset: { path, required: f.required ? '1' : '' } },
        el('label', { for: id }, f.label,
            help ? el('button', {
                type: 'button', class: 'help-btn', 'aria-label': 'what is ' + f.label, 'aria-expanded': 'false', 'aria-controls': id + '-help',
                onclick: (e) => { help.hidden = !help.hidden; e.currentTarget.setAttribute('aria-expanded', String(!help.hidden)); },
            }, '?') : ''),
        f.choices
            ? el('select', { id, name: path, title: f.help, dataset: { keep } },
                f.choices.map((c) => el('option', { value: c, selected: c === (value || f.value) }, c)))
            : el('input', {
                id, name: path, type: 'text', inputmode: f.list ? 'text' : 'decimal',
                value: value ?? '', placeholder: f.required ? 'required' : f.value ?? '', autocomplete: 'off', 'aria-required': f.required ? 'true' : null,
                title: f.help, dataset: { list: f.list ? '1' : '', keep, percent: f.percent ? '1' : '' },
            }),
        el('span', { class: 'unit' }, f.unit === '-' ? '' : f.unit),
        help,
        el('div', { class: 'problem', id: id + '-problem', 'aria-live': 'polite' }));
}

function fieldset(legend, rows, extra = {}) {
    return el('fieldset', extra, el('legend', {}, legend), ...rows);
}

/// The value a text field stands for: a number when it reads as one, a list for list fields,
/// else the text itself (so that the service names what is wrong with it).
export function fieldValue(input) {
    const text = input.value.trim();
    // a strain typed in % is sent as the fraction the spec holds
    const scale = (v) => (input.dataset.percent ? v / 100 : v);
    if (input.dataset.list) {
        const items = text.split(/[\s,;]+/).filter(Boolean);
        const nums = items.map(Number);
        return nums.every(Number.isFinite) ? nums.map(scale) : text;
    }
    if (input.name === 'name') return text;
    const n = Number(text);
    return text !== '' && Number.isFinite(n) ? scale(n) : text;
}

export function setPath(obj, path, value) {
    const keys = path.split('.');
    let o = obj;
    for (const k of keys.slice(0, -1)) o = o[k] ??= {};
    o[keys.at(-1)] = value;
}

export class JobForm {
    /// `onQueued(id)` is called after a job was accepted.
    constructor(root, { onQueued }) {
        this.root = root;
        this.onQueued = onQueued;
        this.values = new Map(); // keep name -> text, kept across kind changes
        this.checks = 0;
        this.render('drained');
        this.applyPreset('Hostun RF dense');
    }

    render(kind) {
        for (const input of this.root.querySelectorAll(CONTROLS)) this.values.set(input.dataset.keep, input.value);
        const keep = (name, def) => (this.values.has(name) ? this.values.get(name) : def);
        const kindSelect = el('select', { id: 'f-kind', name: 'kind', onchange: (e) => this.render(e.target.value) },
            KINDS.map((k) => el('option', { value: k, selected: k === kind }, k)));
        const presetSelect = el('select', {
            id: 'f-preset', 'aria-describedby': 'f-preset-note', onchange: (e) => e.target.value && this.applyPreset(e.target.value),
        }, el('option', { value: '' }, '—'), Object.keys(PRESETS).map((p) => el('option', { value: p, selected: p === this.preset }, p)));

        const gen = generationPrefix(kind);
        const genRow = (sub, f, def) => {
            const name = 'sample.generate.' + sub + f.key;
            return fieldRow(gen + sub + f.key, f, keep(name, def), name);
        };
        const sampleSource = keep('sample_source', 'generate');
        const parts = [
            el('div', { class: 'form-head' },
                el('label', {}, 'kind ', kindSelect),
                el('label', {}, 'preset (Table 1, Fig. 13) ', presetSelect),
                fieldRow('name', { label: 'name', unit: '' }, keep('name', ''))),
            el('p', { class: 'note', id: 'f-preset-note' }, 'The preset fills the sample; ', el('span', { class: 'placeholder-sample' }, 'grey italic'),
                ' values are the defaults an empty field gets; fields marked "required" must be typed.'),
            el('div', { class: 'problem general', id: 'form-problems', 'aria-live': 'polite' }),
        ];
        if (kind !== 'generate') {
            const radio = (value, label) => el('label', { class: 'radio' },
                el('input', {
                    type: 'radio', name: 'sample_source', value, checked: sampleSource === value,
                    onchange: () => this.showSampleSource(value),
                }), label);
            parts.push(fieldset('sample', [
                el('div', { class: 'radios' }, radio('generate', 'generate a new one'), radio('id', 'a stored sample')),
                fieldRow('sample.id', { label: 'sample id', unit: '' }, keep('sample.id', '')),
            ], { id: 'fs-sample' }));
        }
        parts.push(
            fieldset(kind === 'generate' ? 'sample generation (section 4.1)' : 'new sample (section 4.1)',
                [el('p', { class: 'note' }, "The paper's section 4.1: a random cloud is compressed to the target porosity with a temporary adhesion, the adhesion is taken away, and the packing is consolidated to p0."),
                    ...GENERATION_FIELDS.map((f) => genRow('', f, f.required ? '' : f.value))],
                { class: 'generation' }),
            fieldset('contact law (Table 1)',
                TABLE1_CONTACT.map((f) => genRow('contact.', f, f.value)),
                { class: 'generation' }),
            fieldset('generation numerics',
                NUMERICS_FIELDS.map((f) => genRow('numerics.', f, GENERATION_NUMERICS_PREFILL[f.key] ?? '')),
                { class: 'generation' }));
        if (kind !== 'generate') {
            parts.push(
                fieldset(kind.replace('_', ' ') + ' test', [
                    ...(kind === 'program' ? this.programRows(keep)
                        : TEST_FIELDS[kind].map((f) => fieldRow(f.key, f, keep(f.key, f.required ? '' : f.value)))),
                    // a cyclic simple shear's CSR is of sigma_v0' = p0, which the spec must state
                    this.programPreset(keep) === 'cyclic_simple_shear' && kind === 'program'
                        ? fieldRow('p0_kPa', { label: "p0 = σ'v0 of the CSR", unit: 'kPa', required: true }, keep('p0_kPa', ''))
                        : fieldRow('p0_kPa', { label: "p0 (empty: the sample's)", unit: 'kPa' }, keep('p0_kPa', '')),
                    fieldRow('snapshots', SNAPSHOTS_FIELD, keep('snapshots', '')),
                ]),
                fieldset('test numerics', NUMERICS_FIELDS.map((f) => fieldRow('numerics.' + f.key, f,
                    keep('numerics.' + f.key, TEST_NUMERICS_PREFILL[f.key] ?? '')))));
        }
        parts.push(el('div', { class: 'form-actions' },
            el('button', { type: 'submit', id: 'submit-job' }, 'Submit job'),
            el('button', { type: 'button', id: 'check-job', onclick: () => this.check({ focus: true }) }, 'Check'),
            el('span', { class: 'note', id: 'submit-status', 'aria-live': 'polite' })));

        // Each edited field is checked by the service (dry run) as soon as it loses focus, so the
        // problems stand beside the fields before anything is submitted.
        const form = el('form', {
            id: 'job-form', novalidate: true,
            onsubmit: (e) => { e.preventDefault(); this.submit(); },
            onchange: (e) => { if (e.target.type === 'text' || e.target.type === 'textarea') this.check({ focus: false }); },
        }, parts);
        this.root.replaceChildren(form);
        this.kind = kind;
        if (kind !== 'generate') this.showSampleSource(sampleSource);
    }

    /// The program preset chosen (kept across renders), CUSTOM_STAGES for stages typed as JSON.
    programPreset(keep) {
        return keep('program_preset', 'simple_shear');
    }

    /// The program's rows: the choice of preset, then its fields, or the stages' JSON.
    programRows(keep) {
        const chosen = this.programPreset(keep);
        const select = el('select', {
            id: 'f-program-preset', dataset: { keep: 'program_preset' },
            // its own fields replace the last preset's (their values are kept for a return)
            onchange: () => this.render('program'),
        }, [...Object.entries(PROGRAM_PRESETS).map(([name, p]) => [name, `${name}: ${p.label}`]), [CUSTOM_STAGES, 'custom stages (JSON)']]
            .map(([value, label]) => el('option', { value, selected: value === chosen }, label)));
        const head = el('div', { class: 'field program-choice', dataset: { path: 'preset.name' } },
            el('label', { for: 'f-program-preset' }, 'loading program'), select,
            el('div', { class: 'problem', id: 'f-preset-name-problem', 'aria-live': 'polite' }));
        if (chosen !== CUSTOM_STAGES)
            return [head, ...PROGRAM_PRESETS[chosen].fields.map((f) =>
                fieldRow('preset.' + f.key, f, keep('preset.' + f.key, f.required ? '' : f.value)))];
        const id = 'f-stages';
        return [head, el('div', { class: 'field stages', dataset: { path: 'stages' } },
            el('label', { for: id }, STAGES_FIELD.label),
            el('textarea', { id, name: 'stages', rows: 8, spellcheck: 'false', title: STAGES_FIELD.help, dataset: { keep: 'stages' } }, keep('stages', EXAMPLE_STAGES)),
            el('div', { class: 'help note', id: id + '-help' }, STAGES_FIELD.help),
            el('div', { class: 'problem', id: id + '-problem', 'aria-live': 'polite' }))];
    }

    /// A stored sample needs no generation fields; they stay filled for when the choice flips.
    showSampleSource(source) {
        this.values.set('sample_source', source);
        for (const fs of this.root.querySelectorAll('fieldset.generation')) fs.hidden = source === 'id';
        this.root.querySelector('[data-path="sample.id"]').hidden = source !== 'id';
    }

    applyPreset(name) {
        const preset = PRESETS[name];
        this.preset = name;
        if (preset.kind && preset.kind !== this.kind) this.render(preset.kind);
        const gen = generationPrefix(this.kind);
        const set = (path, v) => { const i = this.root.querySelector(`input[name="${path}"]`); if (i) i.value = v; };
        for (const f of TABLE1_CONTACT) set(gen + 'contact.' + f.key, f.value);
        for (const [k, v] of Object.entries(preset.generation)) set(gen + k, v);
        for (const [k, v] of Object.entries(preset.test ?? {})) set(k, v);
        const select = this.root.querySelector('#f-preset');
        if (select) select.value = name;
    }

    /// The spec the form stands for; empty fields are left out (the service's defaults apply).
    spec() {
        const spec = { kind: this.kind };
        const fromId = this.kind !== 'generate' && this.values.get('sample_source') === 'id';
        this.jsonProblem = null;
        for (const input of this.root.querySelectorAll(CONTROLS)) {
            if (!input.name || input.closest('[hidden]') || input.value.trim() === '') continue;
            if (fromId && input.name.startsWith('sample.generate.')) continue;
            setPath(spec, input.name, input.type === 'textarea' ? this.stagesValue(input) : fieldValue(input));
        }
        const program = this.root.querySelector('#f-program-preset')?.value;
        if (this.kind === 'program' && program !== CUSTOM_STAGES) setPath(spec, 'preset.name', program);
        if (this.kind !== 'generate' && !spec.sample) spec.sample = fromId ? { id: '' } : { generate: {} };
        return spec;
    }

    /// The stages typed, parsed; text that is no JSON is sent as it is (the service names the
    /// field) and its syntax error is kept as the field's problem.
    stagesValue(textarea) {
        try {
            return JSON.parse(textarea.value);
        } catch (e) {
            this.jsonProblem = { field: textarea.name, message: `not JSON: ${e.message}` };
            return textarea.value;
        }
    }

    clearProblems() {
        for (const f of this.root.querySelectorAll('.field.invalid')) {
            f.classList.remove('invalid');
            const input = f.querySelector(FIELD_CONTROL);
            input?.removeAttribute('aria-invalid');
            input?.removeAttribute('aria-describedby');
        }
        for (const p of this.root.querySelectorAll('.problem')) p.replaceChildren();
    }

    /// The field row a problem belongs to: its path, else the nearest enclosing path that has a
    /// row ("strain_turning_points[2]" -> "strain_turning_points"), else none (shown on top).
    rowFor(field) {
        let path = field.replace(/\[\d+\]/g, '');
        while (path) {
            const row = this.root.querySelector(`.field[data-path="${CSS.escape(path)}"]`);
            if (row && !row.closest('[hidden]')) return row;
            path = path.includes('.') ? path.slice(0, path.lastIndexOf('.')) : '';
        }
        return null;
    }

    showProblems(problems) {
        const general = this.root.querySelector('#form-problems');
        for (const p of problems) {
            const row = this.rowFor(p.field || '');
            const text = row && row.dataset.path === p.field ? p.message : `${p.field || 'spec'}: ${p.message}`;
            const target = row ? row.querySelector('.problem') : general;
            // a strain field's message speaks of the fraction the service received
            const percent = row?.querySelector(FIELD_CONTROL)?.dataset.percent;
            target.append(el('div', {}, text + (percent ? ' (as a fraction; the field is in %)' : '')));
            if (row) {
                row.classList.add('invalid');
                const input = row.querySelector(FIELD_CONTROL);
                input.setAttribute('aria-invalid', 'true');
                input.setAttribute('aria-describedby', target.id);
            }
        }
    }

    focusFirstProblem() {
        const first = this.root.querySelector(`.field.invalid :is(${FIELD_CONTROL})`);
        if (first) first.focus();
    }

    /// The required fields left empty, as problems of their fields.
    missingRequired() {
        return [...this.root.querySelectorAll('.field[data-required="1"]')]
            .filter((row) => !row.closest('[hidden]') && row.querySelector(FIELD_CONTROL).value.trim() === '')
            .map((row) => ({ field: row.dataset.path, message: 'required: type a value', label: row.querySelector('label').firstChild.textContent }));
    }

    /// Asks the service whether the spec would be accepted, without queuing it. `focus` (the
    /// Check button, a submission) also names the required fields left empty; a field's check
    /// as it loses focus does not, so that the form does not scold while it is being filled.
    async check({ focus, submitting = false }) {
        const status = this.root.querySelector('#submit-status');
        const asked = ++this.checks; // a slower answer to an older check is dropped
        const missing = focus ? this.missingRequired() : [];
        if (session.readOnly) { status.textContent = SIGN_IN_FIRST; return; } // each check would be a 401
        let problems = [], message = '';
        try {
            await api.checkJob(this.spec());
        } catch (e) {
            if (asked !== this.checks) return;
            if (e instanceof ApiError && e.status === 401) { status.textContent = SIGN_IN_FIRST; return; }
            if (!(e instanceof ApiError) || e.problems.length === 0) throw e;
            ({ problems, message } = e);
        }
        if (asked !== this.checks) return;
        if (this.jsonProblem) {
            // the service's word on the text is that it is no list: the syntax error says more
            problems = [this.jsonProblem, ...problems.filter((p) => p.field !== this.jsonProblem.field)];
            message ||= 'the stages are not JSON';
        }
        this.clearProblems();
        if (!problems.length && !missing.length) { status.textContent = 'the spec is valid'; return; }
        const n = problems.length + missing.length;
        status.textContent = (submitting ? 'not submitted: ' : '') +
            (missing.length ? `fill in ${missing.map((m) => m.label).join(', ')} (${n} problem${n === 1 ? '' : 's'})` : message) +
            (missing.length && message ? '; ' + message : '');
        this.showProblems([...missing, ...problems]);
        if (focus) this.focusFirstProblem();
    }

    async submit() {
        const status = this.root.querySelector('#submit-status');
        // an empty required field: refused here, nothing queued (the dry run adds the service's problems)
        if (session.readOnly) { status.textContent = SIGN_IN_FIRST; return; }
        const spec = this.spec();
        if (this.missingRequired().length || this.jsonProblem) return this.check({ focus: true, submitting: true });
        ++this.checks;
        this.clearProblems();
        status.textContent = 'submitting…';
        try {
            const res = await api.submitJob(spec);
            status.textContent = `job ${res.id} queued`;
            this.onQueued(res.id);
        } catch (e) {
            if (e instanceof ApiError && e.status === 401) { status.textContent = SIGN_IN_FIRST; return; }
            if (!(e instanceof ApiError) || e.problems.length === 0) {
                status.textContent = 'not submitted: ' + e.message; // never left at "submitting…"
                throw e;
            }
            status.textContent = e.message;
            this.showProblems(e.problems);
            this.focusFirstProblem();
        }
    }
}
