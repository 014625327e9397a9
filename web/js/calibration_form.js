// A calibration's own parts of the campaign form (campaign_form.js), as rows of fields instead of
// JSON: the initial states (a generation each), the stored references it fits (a checklist, each
// with its state and p0) and the parameters with their bounds (a name the validator accepts, min,
// max, start). Every cell carries the path the service names in its problems
// (states.dense.spheres, references[0].p0_kPa, parameters.eta_r.min), set each time the spec is
// read, so that a problem stands beside the value it is about.
import { api } from './api.js';
import { el } from './dom.js';

const STATE_COLUMNS = [
    { key: 'spheres', label: 'spheres', unit: '' },
    { key: 'target_porosity', label: 'target porosity n_t', unit: '-' },
    { key: 'adhesion_kPa', label: 'adhesion σ_A', unit: 'kPa' },
    { key: 'numerics.inertial_number', label: 'generation I', unit: '-' },
    { key: 'numerics.density_scale', label: 'density scale', unit: '-' },
];
// The validator's parameters and default bounds (jobs/calibration_spec.cpp, default_bounds).
const CONTACT_PARAMETERS = { mu_min: [0.05, 1], mu_max: [0.3, 3], eta_r: [0.02, 1] };
const STATE_PARAMETERS = { adhesion_kPa: [0, 10000], target_porosity: [0.3, 0.5] };
// The columns a reference needs for the objective's terms (q, εv, q_end, q_start).
const NEEDED = ['eps1', 'q_kPa', 'eps_v'];

/// The parameter names the service accepts for these states.
export function parameterNames(states) {
    return [...Object.keys(CONTACT_PARAMETERS), ...states.flatMap((s) => Object.keys(STATE_PARAMETERS).map((f) => `states.${s}.${f}`))];
}

function defaultBounds(name) {
    return CONTACT_PARAMETERS[name] || STATE_PARAMETERS[name.split('.').at(-1)] || ['', ''];
}

/// A typed number as a number; any other text as it is (the service says what is wrong with it).
function valueOf(text) {
    const t = text.trim(), n = Number(t);
    return t !== '' && Number.isFinite(n) ? n : t;
}

const dig = (o, path) => path.split('.').reduce((v, k) => v?.[k], o);

function put(o, path, value) {
    const keys = path.split('.');
    let at = o;
    for (const k of keys.slice(0, -1)) at = at[k] ??= {};
    at[keys.at(-1)] = value;
}

let cells = 0;

/// A table cell holding one control, its problem under it; `label` names the control for
/// assistive technology (the column header alone does not).
function cell(label, control) {
    const id = 'cal-cell-' + ++cells;
    control.id = id;
    control.setAttribute('aria-label', label);
    return el('td', {}, el('div', { class: 'field cell' }, control, el('div', { class: 'problem', id: id + '-problem', 'aria-live': 'polite' })));
}

const textInput = (value, col, placeholder = '') => el('input', { type: 'text', inputmode: 'decimal', value: value ?? '', placeholder, autocomplete: 'off', size: 7, dataset: { col } });

function select(options, value, col) {
    return el('select', { dataset: { col } }, options.map((o) => el('option', { value: o, selected: o === value }, o)));
}

/// A table of rows in a region that scrolls sideways on a phone, with its caption as a heading.
function rowsTable(id, caption, headers, body) {
    return el('div', { class: 'scroll-x rows-box', tabindex: 0, role: 'region', 'aria-label': caption },
        el('table', { class: 'rows-table', id },
            el('caption', { class: 'visually-hidden' }, caption),
            // the buttons' column has a header that only assistive technology reads
            el('thead', {}, el('tr', {}, headers.map((h) => el('th', { scope: 'col' }, h || el('span', { class: 'visually-hidden' }, 'actions'))))),
            body));
}

export class CalibrationFields {
    /// `preset`: {states, references: [{state, p0_kPa}], referencesFrom, parameters} in the
    /// spec's shape; its references are applied to the stored ones (the newest by default).
    /// `onChange()` after a row was added or removed (the form checks the spec again).
    constructor(preset, { onChange }) {
        this.preset = preset;
        this.onChange = onChange;
        this.stored = null;
        this.statesBody = el('tbody', {});
        this.paramsBody = el('tbody', {});
        this.refsBox = el('div', {}, el('p', { class: 'note' }, 'loading the stored references…'));
        for (const [name, gen] of Object.entries(preset.states || {})) this.addState(name, gen);
        for (const [name, b] of Object.entries(preset.parameters || {})) this.addParameter(name, b);
    }

    element() {
        const help = (text) => el('p', { class: 'note' }, text);
        return [
            el('fieldset', { class: 'field-rows' },
                el('legend', {}, 'initial states (section 4.1: a generation each)'),
                help('Each reference starts from one of these states, consolidated to its own p0. Empty cells take the generation\'s defaults.'),
                el('div', { class: 'field', dataset: { path: 'states' } }, el('div', { class: 'problem', id: 'cal-states-problem', 'aria-live': 'polite' })),
                rowsTable('cal-states', 'initial states', ['name', ...STATE_COLUMNS.map((c) => c.label + (c.unit && c.unit !== '-' ? ` [${c.unit}]` : '')), ''], this.statesBody),
                el('button', { type: 'button', class: 'small', id: 'cal-add-state', onclick: () => { this.addState(this.freeName(), {}); this.onChange(); } }, 'add a state')),
            el('fieldset', { class: 'field-rows' },
                el('legend', {}, 'references (stored curves with eps1, q_kPa and eps_v)'),
                el('div', { class: 'field', dataset: { path: 'references' } }, el('div', { class: 'problem', id: 'cal-refs-problem', 'aria-live': 'polite' })),
                this.refsBox),
            el('fieldset', { class: 'field-rows' },
                el('legend', {}, 'parameters (their bounds and start)'),
                help('Empty cells take the service\'s defaults: wide bounds around Table 1, the start at the spec\'s value or the middle.'),
                el('div', { class: 'field', dataset: { path: 'parameters' } }, el('div', { class: 'problem', id: 'cal-params-problem', 'aria-live': 'polite' })),
                rowsTable('cal-params', 'parameters', ['parameter', 'min', 'max', 'start', ''], this.paramsBody),
                el('button', { type: 'button', class: 'small', id: 'cal-add-param', onclick: () => { this.addParameter(this.freeParameter(), {}); this.onChange(); } }, 'add a parameter')),
        ];
    }

    stateNames() {
        return [...this.statesBody.rows].map((r) => r.querySelector('[data-col="name"]').value.trim()).filter(Boolean);
    }

    freeName() {
        const names = this.stateNames();
        for (let k = 1; ; ++k) if (!names.includes(k === 1 ? 'loose' : `state${k}`)) return k === 1 ? 'loose' : `state${k}`;
    }

    freeParameter() {
        const taken = [...this.paramsBody.rows].map((r) => r.querySelector('select').value);
        return parameterNames(this.stateNames()).find((n) => !taken.includes(n)) || 'mu_min';
    }

    addState(name, gen) {
        const nameInput = el('input', { type: 'text', value: name, autocomplete: 'off', size: 8, dataset: { col: 'name' }, onchange: () => this.statesChanged() });
        const tr = el('tr', {}, cell('state name', nameInput),
            ...STATE_COLUMNS.map((c) => cell(`${c.label} of the state`, textInput(dig(gen, c.key), c.key))),
            el('td', {}, el('button', { type: 'button', class: 'small', 'aria-label': 'remove this state', onclick: () => { tr.remove(); this.statesChanged(); this.onChange(); } }, 'remove')));
        this.statesBody.append(tr);
        this.statesChanged();
    }

    addParameter(name, b) {
        const names = parameterNames(this.stateNames());
        const nameSelect = select(names.includes(name) ? names : [...names, name], name, 'name');
        const bounds = () => defaultBounds(nameSelect.value);
        const inputs = ['min', 'max', 'start'].map((k, i) => {
            return textInput(b[k], k, i < 2 ? String(bounds()[i]) : 'default');
        });
        // the placeholders are the bounds the service gives a name without its own
        nameSelect.addEventListener('change', () => inputs.slice(0, 2).forEach((input, i) => { input.placeholder = String(bounds()[i]); }));
        const tr = el('tr', {}, cell('parameter', nameSelect), ...inputs.map((input) => cell(`${input.dataset.col} of the parameter`, input)),
            el('td', {}, el('button', { type: 'button', class: 'small', 'aria-label': 'remove this parameter', onclick: () => { tr.remove(); this.onChange(); } }, 'remove')));
        this.paramsBody.append(tr);
    }

    /// The states' names feed the references' state choices and the per-state parameters.
    statesChanged() {
        const names = this.stateNames();
        for (const s of this.refsBox.querySelectorAll('select[data-col="state"]')) {
            const v = s.value;
            s.replaceChildren(...(names.includes(v) || !v ? names : [...names, v]).map((n) => el('option', { value: n, selected: n === v }, n)));
        }
        const params = parameterNames(names);
        for (const s of this.paramsBody.querySelectorAll('select')) {
            const v = s.value;
            s.replaceChildren(...(params.includes(v) ? params : [...params, v]).map((n) => el('option', { value: n, selected: n === v }, n)));
        }
    }

    /// The stored references (again): the choices made so far are kept; when none is chosen,
    /// the preset's references go to the newest usable ones (or the oldest, as the preset says).
    async refreshReferences() {
        const refs = (await api.references()).references;
        const before = new Map([...this.refsBox.querySelectorAll('tr[data-ref]')].map((tr) => [tr.dataset.ref, this.rowChoice(tr)]));
        const usable = refs.filter((r) => NEEDED.every((c) => r.columns.includes(c)));
        const others = refs.length - usable.length;
        const othersNote = others ? ` ${others} other stored reference(s) lack one of eps1, q_kPa and eps_v.` : '';
        if (!usable.length) {
            this.refsBox.replaceChildren(el('p', { class: 'note', id: 'cal-no-refs' }, 'No stored reference has eps1, q_kPa and eps_v yet: upload one on the References tab.' + othersNote));
            return;
        }
        const chosen = [...before.values()].some((c) => c.use);
        const template = this.preset.references || [];
        const order = this.preset.referencesFrom === 'oldest' ? [...usable].sort((a, b) => a.id - b.id) : [...usable].sort((a, b) => b.id - a.id);
        const fromPreset = new Map(chosen ? [] : order.slice(0, template.length).map((r, i) => [String(r.id), { use: true, ...template[i] }]));
        const names = this.stateNames();
        const rows = usable.map((r) => {
            const c = before.get(String(r.id)) || fromPreset.get(String(r.id)) || { use: false, state: names[0], p0_kPa: 300 };
            const use = el('input', { type: 'checkbox', checked: c.use, dataset: { col: 'use' } }); // the form checks on its change
            use.id = 'cal-ref-' + r.id;
            return el('tr', { dataset: { ref: String(r.id) } },
                el('td', {}, el('div', { class: 'field cell' }, use, ' ', el('label', { for: use.id }, `${r.id}: ${r.name}`), el('span', { class: 'note' }, ` (${r.rows} rows)`),
                    el('div', { class: 'problem', id: use.id + '-problem', 'aria-live': 'polite' }))),
                cell(`state of reference ${r.id}`, select(names.includes(c.state) ? names : [...names, c.state], c.state, 'state')),
                cell(`p0 of reference ${r.id} [kPa]`, textInput(c.p0_kPa, 'p0_kPa')));
        });
        this.refsBox.replaceChildren(
            el('p', { class: 'note', id: 'cal-refs-note' }, 'Tick the curves to fit; each is compared with a drained test from its state at its p0.' + othersNote),
            rowsTable('cal-refs', 'references', ['reference', 'state', 'p0 [kPa]'], el('tbody', {}, rows)));
    }

    rowChoice(tr) {
        const v = (col) => tr.querySelector(`[data-col="${col}"]`);
        return { use: v('use').checked, state: v('state').value, p0_kPa: v('p0_kPa').value };
    }

    /// Adds states, references and parameters to `spec`, and marks each cell with its path.
    fill(spec) {
        const states = {};
        for (const tr of this.statesBody.rows) {
            const name = tr.querySelector('[data-col="name"]').value.trim();
            tr.cells[0].firstChild.dataset.path = 'states.' + name;
            const gen = {};
            for (const input of tr.querySelectorAll('input[data-col]:not([data-col="name"])')) {
                input.closest('.field').dataset.path = `states.${name}.${input.dataset.col}`;
                if (input.value.trim() !== '') put(gen, input.dataset.col, valueOf(input.value));
            }
            states[name] = gen;
        }
        spec.states = states;
        const refs = [];
        for (const tr of this.refsBox.querySelectorAll('tr[data-ref]')) {
            const c = this.rowChoice(tr);
            for (const f of tr.querySelectorAll('.field')) delete f.dataset.path;
            if (!c.use) continue;
            const at = `references[${refs.length}]`;
            tr.cells[0].firstChild.dataset.path = at + '.id';
            tr.cells[1].firstChild.dataset.path = at + '.state';
            tr.cells[2].firstChild.dataset.path = at + '.p0_kPa';
            refs.push({ id: Number(tr.dataset.ref), state: c.state, p0_kPa: valueOf(c.p0_kPa) });
        }
        spec.references = refs;
        const params = {};
        for (const tr of this.paramsBody.rows) {
            const name = tr.querySelector('select').value;
            tr.cells[0].firstChild.dataset.path = 'parameters.' + name;
            const b = {};
            for (const input of tr.querySelectorAll('input[data-col]')) {
                input.closest('.field').dataset.path = `parameters.${name}.${input.dataset.col}`;
                if (input.value.trim() !== '') b[input.dataset.col] = valueOf(input.value);
            }
            params[name] = b;
        }
        if (Object.keys(params).length) spec.parameters = params;
    }
}

/// A problem of one evaluation's job ("states.dense / test / parameters: sample.generate.spheres",
/// jobs/adaptive_campaign.cpp) under the calibration field it comes from: a generation field is
/// the state's, any other the test's.
export function calibrationField(field) {
    const m = /^states\.([^ ]+) \/ test \/ parameters: (.*)$/.exec(field || '');
    if (!m) return field;
    const [, state, path] = m;
    if (path.startsWith('sample.generate.contact.')) return 'parameters.' + path.slice('sample.generate.contact.'.length);
    if (path.startsWith('sample.generate.')) return `states.${state}.${path.slice('sample.generate.'.length)}`;
    return 'test.' + path;
}
