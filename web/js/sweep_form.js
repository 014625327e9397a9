// A sweep's rows in the campaign form (campaign_form.js) as a table instead of JSON: a column per
// overridden field (its dotted path in the base spec, typed in the header), a row per job, an
// empty cell leaving the base's value. Each cell carries the path the service names in its
// problems (rows[1].contact.mu_max), set each time the spec is read.
import { el } from './dom.js';

/// A cell's text as the value sent: a number when it reads as one, JSON for a list or an object,
/// else the text (the service says what is wrong with it).
function valueOf(text) {
    const t = text.trim(), n = Number(t);
    if (t !== '' && Number.isFinite(n)) return n;
    if (/^[[{]/.test(t)) { try { return JSON.parse(t); } catch { /* the text as it is */ } }
    return t;
}

const textOf = (v) => (v === undefined ? '' : typeof v === 'object' ? JSON.stringify(v) : String(v));

let cells = 0;

function cell(tag, label, value, col) {
    const id = 'sweep-cell-' + ++cells;
    return el(tag, {}, el('div', { class: 'field cell' },
        el('input', { id, type: 'text', value, autocomplete: 'off', size: 9, 'aria-label': label, dataset: { col } }),
        el('div', { class: 'problem', id: id + '-problem', 'aria-live': 'polite' })));
}

export class SweepRows {
    /// `rows`: the spec's list of overrides; `onChange()` after a row or a column came or went.
    constructor(rows, { onChange }) {
        this.onChange = onChange;
        this.box = el('div', {});
        const paths = [...new Set(rows.flatMap((r) => Object.keys(r)))];
        this.draw({ paths, values: rows.map((r) => paths.map((p) => textOf(r[p]))) });
    }

    element() {
        return [el('fieldset', { class: 'field-rows' },
            el('legend', {}, 'rows (a job each: the base with these fields changed)'),
            el('p', { class: 'note' }, 'A column per field of the base spec, by its dotted path (contact.mu_max, sample.generate.seed); an empty cell keeps the base\'s value.'),
            el('div', { class: 'field', dataset: { path: 'rows' } }, el('div', { class: 'problem', id: 'sweep-rows-problem', 'aria-live': 'polite' })),
            this.box)];
    }

    /// The table as {paths, values}: the header's paths, each row's cell texts.
    read() {
        const paths = [...this.box.querySelectorAll('thead input')].map((i) => i.value.trim());
        const values = [...this.box.querySelectorAll('tbody tr')].map((tr) => [...tr.querySelectorAll('input')].map((i) => i.value));
        return { paths, values };
    }

    draw({ paths, values }) {
        const change = (f) => () => { const m = this.read(); f(m); this.draw(m); this.onChange(); };
        const remove = (label, f) => el('button', { type: 'button', class: 'small', 'aria-label': label, onclick: change(f) }, '×');
        const head = el('tr', {}, el('th', { scope: 'col' }, 'row'),
            paths.map((p, k) => {
                const th = cell('th', `field ${k + 1} (its dotted path)`, p, 'path');
                th.scope = 'col';
                th.firstChild.append(remove(`remove the column ${p}`, (m) => { m.paths.splice(k, 1); m.values.forEach((r) => r.splice(k, 1)); }));
                return th;
            }),
            el('th', { scope: 'col' }, el('span', { class: 'visually-hidden' }, 'actions')));
        const body = values.map((row, i) => el('tr', {}, el('th', { scope: 'row' }, String(i + 1)),
            paths.map((p, k) => cell('td', `row ${i + 1}: ${p || `field ${k + 1}`}`, row[k] ?? '', 'value')),
            el('td', {}, remove(`remove row ${i + 1}`, (m) => m.values.splice(i, 1)))));
        this.box.replaceChildren(
            el('div', { class: 'scroll-x rows-box', tabindex: 0, role: 'region', 'aria-label': 'rows of the sweep' },
                el('table', { class: 'rows-table', id: 'sweep-rows' }, el('caption', { class: 'visually-hidden' }, 'rows of the sweep'),
                    el('thead', {}, head), el('tbody', {}, body))),
            el('button', { type: 'button', class: 'small', id: 'sweep-add-row', onclick: change((m) => m.values.push(m.values.at(-1)?.slice() ?? m.paths.map(() => ''))) }, 'add a row'),
            ' ',
            el('button', { type: 'button', class: 'small', id: 'sweep-add-column', onclick: change((m) => { m.paths.push(''); m.values.forEach((r) => r.push('')); }) }, 'add a field'));
    }

    /// Adds the rows to `spec` and marks each cell with its path.
    fill(spec) {
        const { paths } = this.read();
        spec.rows = [...this.box.querySelectorAll('tbody tr')].map((tr, i) => {
            const row = {};
            [...tr.querySelectorAll('input')].forEach((input, k) => {
                input.closest('.field').dataset.path = `rows[${i}].${paths[k]}`;
                if (paths[k] && input.value.trim() !== '') row[paths[k]] = valueOf(input.value);
            });
            return row;
        });
    }
}
