// The tables of a campaign's report (calibration_view.js, sample_target_view.js): one row per
// evaluation or probe, the best one marked in words as well as colour, and, where asked, column
// headers that sort (buttons, with aria-sort on the sorted column, as the WAI-ARIA sortable
// table example does).
import { el, fmt } from './dom.js';

/// A cell's text: numbers to 4 digits, lists joined, nothing as a dash.
function cellText(v) {
    if (v === null || v === undefined || v === '') return '–';
    if (typeof v === 'number') return fmt(v);
    if (Array.isArray(v)) return v.map(cellText).join(', ');
    return String(v);
}

const none = (v) => v === null || v === undefined || (typeof v === 'number' && !Number.isFinite(v));

/// `dir` 1 ascending, -1 descending; a missing value stays last whichever way the column is read.
function compare(a, b, dir) {
    if (none(a) || none(b)) return none(a) - none(b);
    return dir * (typeof a === 'number' && typeof b === 'number' ? a - b : String(a).localeCompare(String(b)));
}

/// `columns`: [{key, label, value: (row) => any, text?: (row) => string}]; `isBest(row)` marks
/// a row; `sort` ({key, dir: 1 | -1}) orders the rows and `onSort(sort)` makes the headers
/// buttons that change it. `rowData(row)` gives each row's data- attributes.
export function reportTable({ caption, columns, rows, isBest = () => false, sort, onSort, rowData = () => ({}) }) {
    let ordered = rows;
    if (sort) {
        const col = columns.find((c) => c.key === sort.key) || columns[0];
        ordered = [...rows].sort((a, b) => compare(col.value(a), col.value(b), sort.dir));
    }
    const header = (c) => {
        if (!onSort) return el('th', { scope: 'col' }, c.label);
        const sorted = sort?.key === c.key;
        const next = { key: c.key, dir: sorted ? -sort.dir : 1 };
        return el('th', { scope: 'col', 'aria-sort': sorted ? (sort.dir > 0 ? 'ascending' : 'descending') : undefined },
            el('button', { type: 'button', class: 'sort', dataset: { sort: c.key }, onclick: () => onSort(next) },
                c.label, el('span', { 'aria-hidden': 'true' }, sorted ? (sort.dir > 0 ? ' ▲' : ' ▼') : '')));
    };
    return el('table', { class: 'report-table' },
        el('caption', { class: 'visually-hidden' }, caption),
        el('thead', {}, el('tr', {}, columns.map(header))),
        el('tbody', {}, ordered.map((r) => {
            const best = isBest(r);
            return el('tr', { class: best ? 'best' : undefined, dataset: best ? { ...rowData(r), best: '1' } : rowData(r) },
                columns.map((c, i) => el('td', {}, c.text ? c.text(r) : cellText(c.value(r)),
                    i === 0 && best ? el('span', { class: 'best-mark' }, 'best') : '')));
        })));
}

/// A table too wide for a phone scrolls in a box of its own (focusable, so that a keyboard
/// scrolls it too), not the page.
export function scrolling(label, table) {
    return el('div', { class: 'scroll-x', tabindex: 0, role: 'region', 'aria-label': label }, table);
}
