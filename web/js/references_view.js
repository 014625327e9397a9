// Reference (laboratory) curves: upload a CSV (POST /api/references), list and delete them. The
// CSV's header names the columns with units in brackets: "eps1 [-],q_kPa [kPa]".
import { api, ApiError } from './api.js';
import { el } from './dom.js';

const EXAMPLE = '# drained triaxial, Hostun RF, p0 = 300 kPa\neps1 [-],q_kPa [kPa],eps_v [-]\n0,0,0\n0.01,420,0.004\n0.02,560,0.002\n';

export class ReferencesView {
    /// `onChange()` is called after an upload or a delete.
    constructor(root, { onChange }) {
        this.root = root;
        this.onChange = onChange;
        root.replaceChildren(
            el('form', { id: 'ref-form', class: 'card', onsubmit: (e) => { e.preventDefault(); this.upload(); } },
                el('h3', {}, 'upload a curve (CSV)'),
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
                    el('span', { class: 'note', id: 'ref-status' })),
                el('p', { class: 'note' }, 'Columns named like the series overlay the matching plots: eps1, q_kPa, eps_v, p_kPa, e; per cycle: cycle, du_max_kPa, p_min_kPa; a liquefaction curve: N_liq and CSR. Lines starting with # are comments.')),
            el('table', { class: 'refs' },
                el('thead', {}, el('tr', {}, ['id', 'name', 'columns', 'rows', ''].map((h) => el('th', {}, h)))),
                el('tbody', { id: 'ref-rows' })));
    }

    async refresh() {
        const list = (await api.references()).references;
        this.root.querySelector('#ref-rows').replaceChildren(...list.map((r) => el('tr', { dataset: { ref: r.id } },
            el('td', {}, String(r.id)), el('td', {}, r.name),
            el('td', {}, r.columns.map((c) => (r.units?.[c] ? `${c} [${r.units[c]}]` : c)).join(', ')),
            el('td', {}, String(r.rows)),
            el('td', { class: 'actions' },
                el('a', { href: `/api/references/${r.id}?format=csv`, download: `${r.name}.csv` }, 'CSV'),
                el('button', { class: 'small', onclick: () => this.remove(r.id) }, 'delete')))));
    }

    async upload() {
        const name = this.root.querySelector('#ref-name').value.trim();
        const file = this.root.querySelector('#ref-file').files[0];
        const text = file ? await file.text() : this.root.querySelector('#ref-text').value;
        const status = this.root.querySelector('#ref-status');
        const general = this.root.querySelector('#ref-problems');
        const nameProblem = this.root.querySelector('[data-path="name"] .problem');
        general.replaceChildren();
        nameProblem.replaceChildren();
        try {
            const ref = await api.uploadReference(name, text);
            status.textContent = `stored as reference ${ref.id} (${ref.rows} rows)`;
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

    async remove(id) {
        await api.deleteReference(id);
        await this.refresh();
        this.onChange();
    }
}
