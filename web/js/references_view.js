// Reference (laboratory) curves: upload a CSV (POST /api/references), list and delete them. The
// CSV's header names the columns with units in brackets: "eps1 [%],q_kPa [kPa]". The service
// converts strains to fractions and stresses to kPa on upload (analysis/reference_units.cpp);
// the page says what it converted, and warns when no plot can show the file.
import { api, ApiError } from './api.js';
import { el } from './dom.js';
import { PLOTS } from './plots.js';

/// The plots whose axes the columns fill (a liquefaction curve: N_liq or N, and CSR).
export function plotsFor(columns) {
    const has = (c) => columns.includes(c);
    return PLOTS.filter((p) => (p.liquefaction ? (has('N_liq') || has('N')) && (has('CSR') || has('q_cyc_2p0')) : has(p.x.col) && p.y.some((y) => has(y.col))));
}

const EXAMPLE = '# drained triaxial, Hostun RF, p0 = 300 kPa\neps1 [%],q_kPa [kPa],eps_v [%]\n0,0,0\n1,420,0.4\n2,560,0.2\n';

export class ReferencesView {
    /// `onChange()` is called after an upload or a delete.
    constructor(root, { onChange }) {
        this.root = root;
        this.onChange = onChange;
        root.replaceChildren(
            el('form', { id: 'ref-form', class: 'card', onsubmit: (e) => { e.preventDefault(); this.upload(); } },
                el('h2', {}, 'upload a curve (CSV)'),
                el('div', { class: 'field', dataset: { path: 'name' } },
                    el('label', { for: 'ref-name' }, 'name'), el('input', { id: 'ref-name', type: 'text', autocomplete: 'off' }),
                    el('div', { class: 'problem' })),
                el('div', { class: 'field', dataset: { path: 'file' } },
                    el('label', { for: 'ref-file' }, 'file'), el('input', { id: 'ref-file', type: 'file', accept: '.csv,text/csv,text/plain' })),
                el('div', { class: 'field wide', dataset: { path: 'csv' } },
                    el('label', { for: 'ref-text' }, 'or paste'),
                    el('textarea', { id: 'ref-text', rows: 6, placeholder: EXAMPLE, spellcheck: 'false' })),
                el('div', { class: 'problem general', id: 'ref-problems' }),
                el('div', { class: 'form-actions' },
                    el('button', { type: 'submit', id: 'ref-upload' }, 'Upload'),
                    el('span', { class: 'note', id: 'ref-status', 'aria-live': 'polite' })),
                el('div', { class: 'warning', id: 'ref-warning', role: 'status', hidden: true }),
                el('p', { class: 'note' }, 'Columns named like the series overlay the matching plots: eps1, q_kPa, eps_v, p_kPa, e; per cycle: cycle, du_max_kPa, p_min_kPa; a liquefaction curve: N_liq and CSR. Units in brackets: strains in % or - (fractions), stresses in Pa, kPa or MPa; they are stored as fractions and kPa. Lines starting with # are comments.')),
            el('div', { class: 'card scroll-x', tabindex: 0, role: 'region', 'aria-label': 'stored references' }, el('table', { class: 'refs' },
                el('caption', { class: 'visually-hidden' }, 'stored references'),
                el('thead', {}, el('tr', {}, ['id', 'name', 'columns [stored unit]', 'rows', ''].map((h) => el('th', { scope: 'col' }, h || el('span', { class: 'visually-hidden' }, 'actions'))))),
                el('tbody', { id: 'ref-rows' }))));
    }

    async refresh() {
        const list = (await api.references()).references;
        this.root.querySelector('#ref-rows').replaceChildren(...list.map((r) => el('tr', { dataset: { ref: r.id } },
            el('td', {}, String(r.id)), el('td', {}, r.name),
            el('td', {}, r.columns.map((c) => (r.units?.[c] ? `${c} [${r.units[c]}]` : c)).join(', ')),
            el('td', {}, String(r.rows)),
            el('td', { class: 'actions' },
                el('a', { href: `/api/references/${r.id}?format=csv`, download: `${r.name}.csv` }, 'CSV'),
                el('button', { class: 'small', 'data-action': 'delete', onclick: () => this.remove(r) }, 'delete')))));
    }

    async upload() {
        const name = this.root.querySelector('#ref-name').value.trim();
        const file = this.root.querySelector('#ref-file').files[0];
        const text = file ? await file.text() : this.root.querySelector('#ref-text').value;
        const status = this.root.querySelector('#ref-status');
        const general = this.root.querySelector('#ref-problems');
        const nameProblem = this.root.querySelector('[data-path="name"] .problem');
        const warning = this.root.querySelector('#ref-warning');
        general.replaceChildren();
        nameProblem.replaceChildren();
        warning.hidden = true;
        try {
            const ref = await api.uploadReference(name, text);
            const conv = (ref.converted || []).map((c) => `${c.column} from ${c.from} to ${c.to === '-' ? 'fractions' : c.to}`);
            status.textContent = `stored as reference ${ref.id} (${ref.rows} rows)` + (conv.length ? `; converted ${conv.join(', ')}` : '');
            const plots = plotsFor(ref.columns);
            if (!plots.length) {
                warning.textContent = `No plot can show this reference: its columns (${ref.columns.join(', ')}) match none of the plots' axes. Name them like the series (eps1, q_kPa, eps_v, p_kPa, e, N_liq, CSR).`;
                warning.hidden = false;
            }
            this.root.querySelector('#ref-form').reset();
        } catch (e) {
            if (!(e instanceof ApiError) || e.status >= 500 || e.status === 0) throw e;
            status.textContent = e.message;
            for (const p of e.problems) {
                if (p.field === 'name') nameProblem.append(el('div', {}, p.message));
                else general.append(el('div', {}, `${p.field}: ${p.message}`));
            }
        }
        await this.refresh();
        this.onChange();
    }

    async remove(r) {
        if (!window.confirm(`Delete reference ${r.id} (${r.name})? This cannot be undone.`)) return;
        await api.deleteReference(r.id);
        await this.refresh();
        this.onChange();
    }
}
