// The checks of issue 23 in the web page's end-to-end test (e2e.mjs): a liquefaction campaign
// from the page and its curve, a reference in % converted, a figure set exported, the sample in
// 3D, phone-width layout and an axe-core scan of every tab. Each throws on what it finds wrong.
import AxeBuilder from '@axe-core/playwright';
import fs from 'node:fs';
import path from 'node:path';
import { check, downloadOf, getJson, log, pngInfo } from './e2e_lib.mjs';
import { checkFigureAxes } from './e2e_plots.mjs';

// A loose sample of 300 spheres (fewer make a cell too small for the test), looser than the
// preset's Table 1 state (n_t 0.46 against 0.4445, whose samples take 30 to 100 cycles at 0.1),
// at amplitudes that liquefy in some 5 to 30 cycles: a curve of three points in seconds. The
// generation runs at the quick I = 0.01, not the preset's converged 3e-4: these are the page's
// checks, not the packing's.
export const CAMPAIGN_VALUES = {
    'name': 'e2e liquefaction', 'sample.generate.spheres': '300', 'sample.generate.target_porosity': '0.46',
    'sample.generate.numerics.inertial_number': '0.01',
    'seeds': '1', 'amplitudes': '0.06, 0.08, 0.1',
    'max_cycles': '40', 'test.numerics.inertial_number': '0.01',
};
export const TABS = ['run', 'curves', 'figures', 'sample', 'references', 'campaigns'];

export async function startCampaign(page) {
    await page.click('nav [data-tab="campaigns"]');
    // a preset is always chosen: the quick run when the kind is picked; here the paper's, then made small
    const chosen = await page.locator('#c-preset option:checked').textContent();
    check(/^quick run/.test(chosen), `the campaign form opens on the preset "${chosen}"`);
    await page.selectOption('#c-preset', { label: "the paper's preset (Fig. 15)" });
    for (const [name, value] of Object.entries(CAMPAIGN_VALUES)) await page.fill(`#campaign-form [name="${name}"]`, value);
    await page.click('#c-check');
    await page.locator('#c-status', { hasText: /valid: 4 jobs/ }).waitFor({ timeout: 10000 });
    await page.click('#c-submit');
    await page.locator('#c-status', { hasText: /campaign \d+ queued/ }).waitFor({ timeout: 10000 });
    const id = Number((await page.textContent('#c-status')).match(/campaign (\d+) queued/)[1]);
    log(`campaign ${id} queued from the page`);
    return id;
}

/// Waits for the campaign's jobs, checking that no job's progress goes backwards and that a
/// cyclic test's stage says its cycle out of max_cycles.
export async function waitForCampaign(base, id, bound_s) {
    const best = new Map();
    let cycleStage = '';
    const deadline = Date.now() + bound_s * 1000;
    while (Date.now() < deadline) {
        const c = await getJson(base, `/api/campaigns/${id}`);
        for (const j of c.jobs) {
            const before = best.get(j.id) ?? 0;
            check(j.progress >= before - 1e-12, `job ${j.id}: progress went back from ${before} to ${j.progress}`);
            best.set(j.id, Math.max(before, j.progress));
            if (j.state === 'running' && /cycle \d+ of 40/.test(j.stage)) cycleStage = j.stage;
            if (j.state === 'failed') throw new Error(`campaign job ${j.id} failed`);
        }
        if (c.state === 'done') {
            // a finished job keeps the stage it last reported: a short test may end unseen
            cycleStage ||= c.jobs.map((j) => j.stage).find((st) => /cycle \d+ of 40/.test(st)) || '';
            check(cycleStage !== '', `no cyclic test said "cycle k of 40" (stages: ${c.jobs.map((j) => j.stage).join(', ')})`);
            log(`campaign ${id} done; a stage seen: "${cycleStage}"`);
            return c;
        }
        await new Promise((r) => setTimeout(r, 400));
    }
    throw new Error(`campaign ${id} not done after ${bound_s} s`);
}

/// The campaign's curve in the curve viewer: every liquefied test, the API's slope, the paper's.
export async function checkCampaignCurve(page, base, id, outDir) {
    const c = await getJson(base, `/api/campaigns/${id}`);
    const liq = c.liquefaction;
    const liquefied = liq.runs.filter((r) => r.liquefied).length;
    check(liquefied >= 2 && liq.regression, `the campaign has ${liquefied} liquefied runs and no regression`);
    await page.click('nav [data-tab="campaigns"]');
    await page.click(`tr[data-campaign="${id}"] button`);
    // The plot button is visible already if another campaign was open: wait until this one is
    // shown, or a click under load plots the previous campaign's jobs.
    await page.locator('#campaign-title', { hasText: `campaign ${id}:` }).waitFor({ timeout: 15000 });
    await page.locator('#campaign-plot').waitFor({ state: 'visible' });
    await page.click('#campaign-plot');
    await page.waitForFunction(() => JSON.parse(document.getElementById('curve-chart').dataset.points || '{}').liquefied > 0, null, { timeout: 15000 });
    const points = JSON.parse(await page.getAttribute('#curve-chart', 'data-points'));
    log(`liquefaction curve: ${JSON.stringify(points)}; the API: ${liquefied} liquefied, slope ${liq.regression.slope}`);
    check(points.liquefied === liquefied, `the curve shows ${points.liquefied} liquefied tests, the campaign has ${liquefied}`);
    check(!('runouts' in points) || points.runouts === liq.runs.length - liquefied, 'run-outs do not match');
    const listed = await page.locator('#viewer-jobs li').count();
    check(listed === liq.runs.length, `the viewer lists ${listed} jobs, the campaign has ${liq.runs.length} tests`);
    const slope = Number(await page.textContent('#liq-slope'));
    check(Math.abs(slope - liq.regression.slope) <= 1e-3 * Math.abs(liq.regression.slope), `the page's slope ${slope}, the API's ${liq.regression.slope}`);
    check(points['paper-model'] === 2 && points['paper-experiments'] === 2, "the paper's regression lines are not overlaid");
    // each run's onset of instability (its summary's softening_onset) is marked on q vs p'
    const withOnset = liq.runs.filter((r) => r.softening_onset);
    check(withOnset.length >= 1, 'no run of the campaign has a softening onset');
    await page.click('[data-plot="q_p"]');
    const onsetKeys = withOnset.map((r) => `onset:${r.job_id}`);
    await page.waitForFunction((keys) => keys.every((k) => JSON.parse(document.getElementById('curve-chart').dataset.points || '{}')[k] === 1),
        onsetKeys, { timeout: 15000 });
    log(`q vs p': the onset marked for ${onsetKeys.join(', ')}`);
    await page.locator('#curve-chart').screenshot({ path: path.join(outDir, 'web-e2e-onset.png') });
    await page.click('[data-plot="liquefaction"]');
    return liq;
}

/// A reference in % and the same curve in fractions: the same RMS error against the job.
export async function checkPercentReference(page, base, jobId, eps1, q) {
    const upload = async (name, header, scale) => {
        await page.click('nav [data-tab="references"]');
        await page.fill('#ref-name', name);
        await page.fill('#ref-text', `${header}\n` + eps1.map((e, i) => `${e * scale},${0.9 * q[i]}`).join('\n') + '\n');
        await page.click('#ref-upload');
        await page.locator('#ref-status', { hasText: /stored as reference/ }).waitFor({ timeout: 10000 });
        return page.textContent('#ref-status');
    };
    const pct = await upload('lab curve in %', 'eps1 [%],q_kPa [kPa]', 100);
    check(/converted eps1 from % to fractions/.test(pct), `the upload does not say it converted %: "${pct}"`);
    await upload('lab curve in fractions', 'eps1 [-],q_kPa [kPa]', 1);
    const refs = (await getJson(base, '/api/references')).references;
    const byName = (n) => refs.find((r) => r.name === n).id;
    const rms = async (ref) => (await getJson(base, `/api/compare?x=eps1&y=q_kPa&jobs=${jobId}&refs=${ref}`)).curves[0].rms;
    const [a, b] = [await rms(byName('lab curve in %')), await rms(byName('lab curve in fractions'))];
    log(`RMS of job ${jobId}: against the % reference ${a}, against the fraction one ${b}`);
    check(Math.abs(a - b) <= 1e-6 * Math.max(1, b), `RMS ${a} against the % reference, ${b} against fractions`);
    check(refs.find((r) => r.name === 'lab curve in %').units.eps1 === '-', 'the % reference is not stored in fractions');
    // a file no plot can show is accepted with a warning
    await page.fill('#ref-name', 'unplottable');
    await page.fill('#ref-text', 'time [s],force [N]\n0,1\n1,2\n');
    await page.click('#ref-upload');
    await page.locator('#ref-warning', { hasText: /No plot can show/ }).waitFor({ timeout: 10000 });
    return a;
}

/// The job's figure set (drained: two panels), exported as SVG and as a 300-dpi PNG.
export async function checkFigureSet(page, jobId, outDir) {
    await page.click('nav [data-tab="run"]');
    await page.click(`tr[data-job="${jobId}"] [data-action="figures"]`);
    await page.waitForFunction(() => document.querySelectorAll('#fig-panels canvas[data-total-points]').length === 2, null, { timeout: 15000 });
    const svg = await downloadOf(page, '#fig-svg');
    const text = svg.bytes.toString('utf8');
    const curves = (text.match(/<polyline data-curve=/g) || []).length;
    check(text.includes('<svg xmlns="http://www.w3.org/2000/svg"') && curves === 2, `the SVG export has ${curves} curves`);
    check(/ε1 \[%\]/.test(text) && /εv \[%\]/.test(text), 'the SVG axes do not show strains in %');
    const png = await downloadOf(page, '#fig-png');
    const info = pngInfo(png.bytes);
    const cssWidth = await page.evaluate(() => [...document.querySelectorAll('#fig-panels canvas')].reduce((w, c) => Math.max(w, window.vslCharts[c.id].chart.width), 0));
    log(`figure set: SVG ${text.length} bytes, ${curves} curves; PNG ${info.width}x${info.height}, pHYs ${info.ppm}`);
    check(info.ppm && info.ppm[0] === 11811 && info.ppm[2] === 1, `the PNG does not say 300 dpi (pHYs ${info.ppm})`);
    check(Math.abs(info.width - 2 * Math.floor(cssWidth) * 300 / 96) <= 4, `the PNG is ${info.width} px wide, not 2 panels of ${cssWidth} CSS px at 300 dpi`);
    await checkFigureAxes(page, 2, `drained job ${jobId}`);
    // a panel's axis limits (zoom): ε1 up to 1 %
    const xmax = '.limits[data-panel="0"] input[data-end="xmax"]';
    await page.fill(xmax, '1');
    await page.press(xmax, 'Tab');
    const zoomed = await page.evaluate(() => window.vslCharts['fig-chart-0'].chart.scales.x.max);
    check(zoomed === 1, `the first panel's x axis ends at ${zoomed} after a limit of 1 %`);
    fs.writeFileSync(path.join(outDir, 'web-e2e-figure.svg'), svg.bytes);
    fs.writeFileSync(path.join(outDir, 'web-e2e-figure.png'), png.bytes);
}

/// The sample of `jobId` in 3D: spheres and the force network drawn (pixels), the VTK file.
export async function checkSample3D(page, base, jobId) {
    await page.click('nav [data-tab="sample"]');
    await page.fill('#sample-job', String(jobId));
    await page.click('#sample-load');
    const list = await getJson(base, `/api/jobs/${jobId}/snapshots`);
    check(list.count >= 3, `job ${jobId} stored ${list.count} snapshots, not 3 or more`);
    const ready = async (index) => page.waitForFunction((k) => {
        const c = document.getElementById('sample-canvas');
        return c.dataset.index === String(k) && c.dataset.loading === '0' && Number(c.dataset.forceLines) > 0;
    }, index, { timeout: 30000 });
    await ready(list.count - 1); // the view opens on the last snapshot: the sheared sample
    const snap = await getJson(base, `/api/jobs/${jobId}/snapshots/${list.count - 1}`);
    const spheres = Number(await page.getAttribute('#sample-canvas', 'data-spheres'));
    check(spheres === snap.spheres, `the view draws ${spheres} spheres, the snapshot has ${snap.spheres}`);
    const compressive = snap.contacts.normal_force_N.filter((f) => f > 0).length;
    const lines = Number(await page.getAttribute('#sample-canvas', 'data-force-lines'));
    check(lines === compressive, `the force network draws ${lines} contacts, ${compressive} are compressive`);
    check(await page.locator('#sample-loading').isHidden(), 'the loading indicator stays up after the snapshot is drawn');
    check(Number(await page.getAttribute('#rose-canvas', 'data-contacts')) > 0, 'no rose of contact normals beside the 3D view');
    // the slider over every snapshot, each in its own colour range: its label's strain and the
    // displacement legend follow it
    const legend = async () => ({
        text: await page.textContent('#sample-legend-range'),
        min: Number(await page.getAttribute('#sample-canvas', 'data-legend-min')), max: Number(await page.getAttribute('#sample-canvas', 'data-legend-max')),
    });
    await page.selectOption('#sample-scale', 'snapshot');
    await page.waitForFunction(() => document.getElementById('sample-canvas').dataset.scale === 'snapshot', null, { timeout: 10000 });
    const seen = [];
    for (let k = 0; k < list.count; ++k) {
        await page.locator('#sample-slider').fill(String(k));
        await ready(k);
        const step = await page.textContent('#sample-step');
        check(step.startsWith(`snapshot ${k + 1} of ${list.count}`), `slider at ${k}: the label reads "${step}"`);
        const strain = Number(step.match(/ε₁ = ([-\d.e]+) %/)?.[1]);
        check(Math.abs(strain - 100 * list.snapshots[k].axial_strain) <= 0.006 * Math.abs(strain) + 1e-9, `slider at ${k}: the label's strain ${strain} %, the snapshot's ${100 * list.snapshots[k].axial_strain} %`);
        seen.push({ strain, legendMax: Number(await page.getAttribute('#sample-canvas', 'data-legend-max')), legend: await legend() });
    }
    check(seen[0].strain === 0 && seen[0].legendMax === 0, `the first snapshot (before loading) shows strain ${seen[0].strain} % and displacement up to ${seen[0].legendMax} mm`);
    check(seen.every((v, k) => k === 0 || v.strain > seen[k - 1].strain), `the strains along the slider do not grow: ${seen.map((v) => v.strain).join(', ')}`);
    check(seen[seen.length - 1].legendMax > 0, 'the sheared sample shows no displacement since the first snapshot');
    check(/displacement since the first snapshot \[mm\]: [\d.e-]+ \(dark\) to [\d.e-]+ \(yellow\), this snapshot's range/.test(await page.textContent('#sample-legend-range')), 'the legend does not name the displacement\'s range');
    const [early, late] = [seen[1].legend, seen[list.count - 1].legend];
    check(early.text !== late.text && early.max < late.max, `per snapshot, the legend reads "${early.text}" at snapshot 2 and "${late.text}" at the last`);
    const fixed = await checkFixedScale(page, list, ready, legend, seen);
    // the canvas' pixels: not blank, and some of the force network's dark red
    const px = await page.evaluate(() => {
        const c = document.getElementById('sample-canvas');
        const img = new Image();
        return new Promise((resolve) => {
            img.onload = () => {
                const t = document.createElement('canvas');
                t.width = c.width; t.height = c.height;
                const g = t.getContext('2d');
                g.drawImage(img, 0, 0);
                const d = g.getImageData(0, 0, t.width, t.height).data;
                let coloured = 0, red = 0;
                for (let i = 0; i < d.length; i += 4) {
                    if (d[i] < 240 || d[i + 1] < 240 || d[i + 2] < 240) ++coloured;
                    if (d[i] > 90 && d[i] > 2 * d[i + 1] && d[i] > 2 * d[i + 2]) ++red;
                }
                resolve({ coloured: coloured / (d.length / 4), red: red / (d.length / 4) });
            };
            img.src = c.toDataURL('image/png');
        });
    });
    log(`3D view: ${spheres} spheres, ${lines} force lines, slider over ${list.count} snapshots (eps1 ${seen.map((v) => v.strain).join(' -> ')} %, displacement up to ${seen[seen.length - 1].legendMax} mm); legend per snapshot "${early.text}" -> "${late.text}", fixed "${fixed}"; ${(100 * px.coloured).toFixed(1)} % of pixels drawn, ${(100 * px.red).toFixed(2)} % force red`);
    check(px.coloured > 0.05, `the WebGL canvas is blank (${px.coloured} of its pixels drawn)`);
    check(px.red > 0.001, 'no force network in the picture');
    const vtu = await (await fetch(`${base}/api/jobs/${jobId}/snapshots/${list.count - 1}?format=vtu&part=particles`)).text();
    check(vtu.includes(`NumberOfPoints="${snap.spheres}"`) && vtu.includes('Name="displacement_m"'), 'the .vtu download does not hold the sample\'s spheres and displacements');
}

/// The colour scale fixed over all snapshots: the same legend at two places of the slider, its
/// range that of every snapshot's own ranges together.
async function checkFixedScale(page, list, ready, legend, seen) {
    await page.selectOption('#sample-scale', 'fixed');
    await page.waitForFunction(() => document.getElementById('sample-canvas').dataset.scale === 'fixed', null, { timeout: 30000 });
    const at = async (k) => {
        await page.locator('#sample-slider').fill(String(k));
        await ready(k);
        await page.waitForFunction(() => document.getElementById('sample-canvas').dataset.scale === 'fixed', null, { timeout: 30000 });
        return legend();
    };
    const [a, b] = [await at(1), await at(list.count - 1)];
    check(a.text === b.text && a.min === b.min && a.max === b.max, `the fixed scale reads "${a.text}" at snapshot 2, "${b.text}" at the last`);
    const lo = Math.min(...seen.map((v) => v.legend.min)), hi = Math.max(...seen.map((v) => v.legend.max));
    check(a.min === lo && a.max === hi, `the fixed scale runs ${a.min} … ${a.max}, the snapshots' ranges together ${lo} … ${hi}`);
    check(a.text.endsWith(`one scale over all ${list.count} snapshots`), `the fixed scale's legend does not say so: "${a.text}"`);
    return a.text;
}

/// Every tab at 390 px and 1400 px: no page error or banner, no horizontal overflow, screenshots,
/// and an axe-core scan with no serious or critical violation.
export async function checkLayoutAndAxe(page, outDir, checkClean) {
    const found = [];
    for (const [w, h, tag] of [[1400, 900, 'desktop'], [390, 844, 'phone']]) {
        await page.setViewportSize({ width: w, height: h });
        for (const tab of TABS) {
            await page.click(`nav [data-tab="${tab}"]`);
            await page.waitForTimeout(300); // the tab's refresh (a render, not a check)
            await checkClean(`${tag} ${tab} tab`); // no page error, console error or banner on any tab
            const selected = await page.getAttribute(`nav [data-tab="${tab}"]`, 'aria-selected');
            check(selected === 'true', `tab ${tab}: aria-selected is ${selected}`);
            const overflow = await page.evaluate(() => document.documentElement.scrollWidth - document.documentElement.clientWidth);
            check(overflow <= 0, `${tag} ${tab}: the page is ${overflow} px wider than the ${w} px window`);
            await page.screenshot({ path: path.join(outDir, `web-${tag}-${tab}.png`), fullPage: true });
            const axe = await new AxeBuilder({ page }).analyze();
            for (const v of axe.violations.filter((x) => x.impact === 'serious' || x.impact === 'critical'))
                found.push(`${tag} ${tab}: ${v.id} (${v.impact}): ${v.nodes.slice(0, 3).map((n) => n.target.join(' ')).join('; ')}`);
            log(`${tag} ${tab}: no overflow; axe: ${axe.passes.length} rules passed, violations: ${axe.violations.map((v) => `${v.id} (${v.impact})`).join(', ') || 'none'}`);
        }
    }
    check(found.length === 0, 'axe-core: ' + found.join(' | '));
}
