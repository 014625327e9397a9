// One Chart.js chart of x-y curves (Chart is the UMD global of web/vendor/chart.umd.min.js).
// What it holds is also written on its canvas (data-points: points per dataset, by key) so
// that a test, or a curious reader, can check the chart against the API without reading pixels.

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
    if (d.style === 'markers') return { ...base, showLine: false, pointRadius: 4, pointStyle: d.pointStyle || 'circle' };
    if (d.style === 'regression') return { ...base, showLine: true, pointRadius: 0, pointStyle: 'line', borderWidth: 2, borderDash: [8, 4] };
    return { ...base, showLine: true, pointRadius: 1.5, borderWidth: 1.8, borderDash: d.dash || [] };
}

/// The nearest of 1, 2, 5 x 10^k below (or above) v > 0: a log axis labels its ends, so they
/// had better be round.
function niceLog(v, up) {
    const k = Math.floor(Math.log10(v));
    const steps = [1, 2, 5, 10].map((m) => m * 10 ** k);
    return up ? steps.find((s) => s >= v * (1 - 1e-12)) : steps.reverse().find((s) => s <= v * (1 + 1e-12));
}

/// Axis bounds that Chart.js would get wrong: a y that does not vary (e of an undrained test)
/// gets a visible range instead of ticks in the 12th digit, and a log x axis round ends with
/// room around its extreme points (a run-out at max_cycles would sit on the border).
function axisBounds(datasets, xLog) {
    const xs = datasets.flatMap((d) => d.points.map((p) => p.x));
    const ys = datasets.flatMap((d) => d.points.map((p) => p.y));
    const bounds = { x: {}, y: {} };
    if (ys.length) {
        const lo = Math.min(...ys), hi = Math.max(...ys), mid = (lo + hi) / 2;
        if (hi - lo <= 1e-9 * Math.max(Math.abs(mid), 1e-12)) {
            const pad = Math.abs(mid) > 0 ? 0.01 * Math.abs(mid) : 1;
            bounds.y = { suggestedMin: mid - pad, suggestedMax: mid + pad };
        }
    }
    if (xLog && xs.length) bounds.x = { min: niceLog(Math.min(...xs) / 1.2, false), max: niceLog(Math.max(...xs) * 1.2, true) };
    return bounds;
}

export class ChartView {
    constructor(canvas) {
        this.canvas = canvas;
        this.datasets = [];
        this.chart = null;
        window.vslCharts = window.vslCharts || {};
        window.vslCharts[canvas.id] = this;
    }

    /// Replaces the chart: axes, titles and datasets [{label, points: [{x, y}], colour, style}].
    draw({ title, subtitle, xLabel, yLabel, xLog = false, datasets }) {
        this.datasets = datasets;
        this.xLabel = xLabel;
        this.yLabel = yLabel;
        if (this.chart) this.chart.destroy();
        const bounds = axisBounds(datasets, xLog);
        this.chart = new Chart(this.canvas, {
            type: 'scatter',
            data: { datasets: datasets.map(datasetOptions) },
            plugins: [whiteBackground],
            options: {
                animation: false,
                responsive: true,
                maintainAspectRatio: false,
                interaction: { mode: 'nearest', intersect: false },
                plugins: {
                    title: { display: Boolean(title), text: title, font: { size: 15 } },
                    subtitle: { display: Boolean(subtitle), text: subtitle || '' },
                    legend: { position: 'bottom', labels: { usePointStyle: true } },
                },
                scales: {
                    x: { type: xLog ? 'logarithmic' : 'linear', title: { display: true, text: xLabel }, ...bounds.x },
                    y: { type: 'linear', title: { display: true, text: yLabel }, grace: '5%', ...bounds.y },
                },
            },
        });
        const counts = Object.fromEntries(datasets.map((d) => [d.key || d.label, d.points.length]));
        this.canvas.dataset.points = JSON.stringify(counts);
        this.canvas.dataset.totalPoints = String(datasets.reduce((n, d) => n + d.points.length, 0));
    }

    clear() {
        this.draw({ title: '', xLabel: '', yLabel: '', datasets: [] });
    }

    png() {
        return this.chart.toBase64Image('image/png', 1);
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
