// One Chart.js chart of x-y curves (Chart is the UMD global of web/vendor/chart.umd.min.js).
// What it holds is also written on its canvas (data-points: points per dataset, by key) so
// that a test, or a curious reader, can check the chart against the API without reading pixels,
// and as the canvas' text alternative (role img, aria-label) for those who cannot see it.
import { fmt } from './dom.js';

const PALETTE = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#8c564b', '#e377c2', '#7f7f7f', '#bcbd22'];

export function colour(i) {
    return PALETTE[i % PALETTE.length];
}

// Exported PNGs get a white background (a canvas is transparent where nothing was drawn).
const whiteBackground = {
    id: 'whiteBackground',
    beforeDraw(chart) {
        const { ctx, width, height } = chart;
        ctx.save();
        ctx.globalCompositeOperation = 'destination-over';
        ctx.fillStyle = '#ffffff';
        ctx.fillRect(0, 0, width, height);
        ctx.restore();
    },
};

function datasetOptions(d) {
    const base = { label: d.label, data: d.points, borderColor: d.colour, backgroundColor: d.colour, parsing: false };
    // a marker of a point of a curve (d.onTop) is drawn over the curves: Chart.js draws lower orders last
    if (d.style === 'markers') return { ...base, showLine: false, pointRadius: d.radius || 4, pointStyle: d.pointStyle || 'circle', ...(d.onTop ? { order: -1, borderWidth: 3 } : {}) };
    if (d.style === 'regression') return { ...base, showLine: true, pointRadius: 0, pointStyle: 'line', borderWidth: 2, borderDash: d.dash || [8, 4] };
    // two curves of one job (du and p' per cycle) differ by their marker, which the legend shows
    return { ...base, showLine: true, pointRadius: d.pointStyle ? 2.5 : 1.5, pointStyle: d.pointStyle || 'circle', borderWidth: 1.8, borderDash: d.dash || [] };
}

/// The nearest of 1, 2, 5 x 10^k below (or above) v > 0: a log axis labels its ends, so they
/// had better be round.
function niceLog(v, up) {
    const k = Math.floor(Math.log10(v));
    const steps = [1, 2, 5, 10].map((m) => m * 10 ** k);
    return up ? steps.find((s) => s >= v * (1 - 1e-12)) : steps.reverse().find((s) => s <= v * (1 + 1e-12));
}

/// A log axis labels 1, 2 and 5 x 10^k only: every minor tick labelled crowds (e-log p').
function logTick(v) {
    const m = v / 10 ** Math.floor(Math.log10(v) + 1e-12);
    return [1, 2, 5].some((k) => Math.abs(m - k) < 1e-6) ? fmt(v) : '';
}

/// Axis bounds that Chart.js would get wrong: a y that does not vary (e of an undrained test)
/// gets a visible range instead of ticks in the 12th digit, and a log x axis round ends with
/// room around its extreme points (a run-out at max_cycles would sit on the border). Typed
/// limits (zoom) win over both.
function axisBounds(datasets, xLog, limits = {}) {
    const xs = datasets.flatMap((d) => d.points.map((p) => p.x));
    const ys = datasets.flatMap((d) => d.points.map((p) => p.y));
    const bounds = { x: {}, y: {} };
    if (ys.length) {
        const lo = Math.min(...ys), hi = Math.max(...ys), mid = (lo + hi) / 2;
        if (hi - lo <= 1e-9 * Math.max(Math.abs(mid), 1e-12)) {
            const pad = Math.abs(mid) > 0 ? 0.01 * Math.abs(mid) : 1;
            bounds.y = { suggestedMin: mid - pad, suggestedMax: mid + pad };
        } else {
            bounds.y = niceLinear(lo, hi);
        }
    }
    if (xLog && xs.length) bounds.x = { min: niceLog(Math.min(...xs) / 1.2, false), max: niceLog(Math.max(...xs) * 1.2, true) };
    // one end typed: the other stays at the data's (Chart.js would fit it to the points left)
    if ((limits.xmin !== undefined || limits.xmax !== undefined) && xs.length && !xLog) {
        bounds.x.min ??= Math.min(...xs);
        bounds.x.max ??= Math.max(...xs);
    }
    if (limits.xmin !== undefined) bounds.x.min = limits.xmin;
    if (limits.xmax !== undefined) bounds.x.max = limits.xmax;
    if (limits.ymin !== undefined || limits.ymax !== undefined) delete bounds.y.ticks; // a zoom picks its own step
    if (limits.ymin !== undefined) bounds.y.min = limits.ymin;
    if (limits.ymax !== undefined) bounds.y.max = limits.ymax;
    return bounds;
}

/// Round y ends and step for data in [lo, hi]: ends on multiples of a 1-2-2.5-5 step, and a
/// start that is 0 when the data dip below it by less than 2 % of their range (q(0) = -0.14 kPa
/// drew the q axis from -200 kPa).
function niceLinear(lo, hi) {
    const range = hi - lo;
    if (!(range > 0)) return {};
    const raw = range / 6, mag = 10 ** Math.floor(Math.log10(raw));
    const step = [1, 2, 2.5, 5, 10].map((m) => m * mag).find((v) => v >= raw * (1 - 1e-9));
    let min = Math.floor(lo / step + 1e-9) * step, max = Math.ceil(hi / step - 1e-9) * step;
    if (lo < 0 && lo > -0.02 * range) min = 0;
    if (hi > 0 && hi - max > 0 && hi - max < 0.02 * range) max = hi;
    return { min, max, ticks: { stepSize: step } };
}

/// The chart in words: what a screen reader says for the canvas.
function describe(title, xLabel, yLabel, datasets) {
    const range = (vs) => (vs.length ? `${fmt(Math.min(...vs))} to ${fmt(Math.max(...vs))}` : 'none');
    const parts = datasets.map((d) => `${d.label}: ${d.points.length} points, x ${range(d.points.map((p) => p.x))}, y ${range(d.points.map((p) => p.y))}`);
    return `${title || 'chart'}: ${yLabel} against ${xLabel}. ${parts.length ? parts.join('; ') : 'No curves.'}`;
}

/// The Chart.js configuration of a drawing; `scale` renders it at that many device pixels per
/// CSS pixel (300 dpi exports).
function config(spec, scale) {
    const { title, subtitle, xLabel, yLabel, xLog = false, xInteger = false, datasets, limits } = spec;
    const bounds = axisBounds(datasets, xLog, limits);
    return {
        type: 'scatter',
        data: { datasets: datasets.map(datasetOptions) },
        plugins: [whiteBackground],
        options: {
            animation: false,
            responsive: !scale,
            maintainAspectRatio: false,
            devicePixelRatio: scale || undefined,
            interaction: { mode: 'nearest', intersect: false },
            plugins: {
                title: { display: Boolean(title), text: title, font: { size: 15 }, color: '#1d2939' },
                subtitle: { display: Boolean(subtitle), text: subtitle || '' },
                legend: { position: 'bottom', labels: { usePointStyle: true } },
            },
            scales: {
                // bounds 'data': x spans the data; y gets round ends of its own (niceLinear)
                x: { type: xLog ? 'logarithmic' : 'linear', bounds: 'data', title: { display: true, text: xLabel }, ticks: xLog ? { callback: logTick, autoSkip: true } : xInteger ? { precision: 0 } : {}, ...bounds.x },
                y: { type: 'linear', title: { display: true, text: yLabel }, ...bounds.y },
            },
        },
    };
}

export class ChartView {
    constructor(canvas) {
        this.canvas = canvas;
        this.datasets = [];
        this.chart = null;
        this.spec = null;
        canvas.setAttribute('role', 'img');
        canvas.setAttribute('aria-label', 'chart: nothing drawn yet');
        window.vslCharts = window.vslCharts || {};
        window.vslCharts[canvas.id] = this;
    }

    /// Replaces the chart: axes, titles, limits and datasets [{label, points: [{x, y}], colour, style}];
    /// `xInteger` labels x at whole numbers only (a count: evaluations, cycles).
    draw(spec) {
        const { title, xLabel, yLabel, datasets } = spec;
        this.spec = spec;
        this.datasets = datasets;
        this.xLabel = xLabel;
        this.yLabel = yLabel;
        if (this.chart) this.chart.destroy();
        this.chart = new Chart(this.canvas, config(spec));
        const counts = Object.fromEntries(datasets.map((d) => [d.key || d.label, d.points.length]));
        this.canvas.dataset.points = JSON.stringify(counts);
        this.canvas.dataset.totalPoints = String(datasets.reduce((n, d) => n + d.points.length, 0));
        const text = describe(title, xLabel, yLabel, datasets);
        this.canvas.setAttribute('aria-label', text);
        this.canvas.textContent = text;
    }

    setLimits(limits) {
        if (this.spec) this.draw({ ...this.spec, limits });
    }

    clear() {
        this.draw({ title: '', xLabel: '', yLabel: '', datasets: [] });
    }

    png() {
        return this.chart.toBase64Image('image/png', 1);
    }

    /// The same chart drawn again at `scale` device pixels per CSS pixel, on a canvas of its own:
    /// a PNG at 300 dpi is this at 300 / 96.
    async renderScaled(scale) {
        const { width, height } = this.chart;
        const holder = document.createElement('div');
        holder.style.cssText = `position:fixed;left:-10000px;top:0;width:${width}px;height:${height}px`;
        const canvas = document.createElement('canvas');
        canvas.style.width = width + 'px';
        canvas.style.height = height + 'px';
        // CSS pixels: Chart.js multiplies them by its devicePixelRatio option
        canvas.width = width;
        canvas.height = height;
        holder.append(canvas);
        document.body.append(holder);
        const c = new Chart(canvas, config(this.spec, scale));
        c.draw();
        return { canvas, width, height, done: () => { c.destroy(); holder.remove(); } };
    }

    /// The plotted data, one row per point: dataset label, x, y.
    csv() {
        const quote = (s) => (/[",\n]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s);
        const lines = [['curve', this.xLabel, this.yLabel].map(quote).join(',')];
        for (const d of this.datasets)
            for (const p of d.points) lines.push([quote(d.label), p.x, p.y].join(','));
        return lines.join('\n') + '\n';
    }
}
