// The job panel checks of issue 38 in the web page's end-to-end test (e2e.mjs), on what the
// user sees: the drained test's panel shows n0 and its steps with their units and the API's
// values (to the digits shown), the friction angle at the peak from the API's q and p', the
// spec as the service stored it, and a column plotter whose chart spans the chosen columns; a
// job that fails at run time says why in words; a liquefied cyclic test's panel says so in
// words, with the API's N_liq and softening onset. Each throws on what it finds wrong.
import { check, getJson, log } from './e2e_lib.mjs';
import { checkAxes } from './e2e_plots.mjs';

// A generation the worker gives up on at once: 10 steps cannot reach the target porosity (the
// spec is valid, so the service queues it; it fails in its first chunk).
const FAILING_SPEC = { kind: 'generate', name: 'e2e fails', spheres: 300, equilibrium: { max_steps: 10 } };
const FAILED_BOUND_S = 240; // a guard: the workers may be busy with the campaign's tests

/// Queues FAILING_SPEC through the page's own session (the token mode's cookie), ahead of the
/// queue; answers its id.
export async function submitFailingJob(page) {
    const job = await page.evaluate(async (spec) => {
        const res = await fetch('/api/jobs?priority=1000', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(spec) });
        return res.json();
    }, FAILING_SPEC);
    check(Number.isInteger(job.id), `the failing spec was not queued: ${JSON.stringify(job)}`);
    log(`job ${job.id} queued to fail (equilibrium.max_steps 10)`);
    return job.id;
}

/// Opens job `id` from the job list's "details" and waits for its panel in `state`.
export async function openPanel(page, id, state, bound_s) {
    await page.click('nav [data-tab="run"]');
    await page.locator(`tr[data-job="${id}"] [data-action="open"]`).click({ timeout: 15000 });
    await page.waitForSelector(`#job-panel[data-job="${id}"][data-state="${state}"]`, { timeout: bound_s * 1000 });
    const text = await page.innerText('#job-panel');
    check(!/undefined|NaN/.test(text), `job ${id}'s panel prints undefined or NaN: ${text.slice(0, 400)}`);
    return text;
}

/// The failed job's panel: the job row's reason, in words, and no sample numbers.
export async function checkFailedPanel(page, base, id) {
    await openPanel(page, id, 'failed', FAILED_BOUND_S);
    const job = await getJson(base, `/api/jobs/${id}`);
    check(job.state === 'failed' && job.error, `job ${id} is ${job.state} (${job.error})`);
    const said = (await page.textContent('#jp-state')).trim();
    check(said === `This job failed: ${job.error}`, `the panel says "${said}", the job row's error is "${job.error}"`);
    check(/did not reach/.test(said) && !/[{}]/.test(said), `the failure is not said in words: "${said}"`);
    check(await page.locator('#jp-summary tr[data-key="n0"]').count() === 0, 'a failed generation shows a porosity');
    log(`failed job ${id}: the panel says "${said}"`);
}

/// A summary row as shown: its name, value and unit.
export async function row(page, key) {
    const tr = page.locator(`#jp-summary tr[data-key="${key}"]`);
    check(await tr.count() === 1, `the panel has no row ${key}`);
    return { name: (await tr.locator('th').textContent()).trim(), text: (await tr.locator('td.num').textContent()).trim(), unit: (await tr.locator('td.unit').textContent()).trim() };
}

/// The drained job's numbers on its panel against the API's summary, to the digits shown.
async function checkNumbers(page, summary) {
    const n0 = await row(page, 'n0');
    check(/porosity/.test(n0.name) && n0.unit === '-', `n0's row: ${JSON.stringify(n0)}`);
    check(Number(n0.text) === Number(summary.n0.toPrecision(4)), `the panel's n0 ${n0.text}, the API's ${summary.n0}`);
    const steps = await row(page, 'steps');
    check(/steps/.test(steps.name) && steps.unit === 'steps', `steps' row: ${JSON.stringify(steps)}`);
    check(Number(steps.text) === summary.steps, `the panel's steps ${steps.text}, the API's ${summary.steps}`);
    const z0 = await row(page, 'z0'), zm0 = await row(page, 'zm0');
    check(Number(z0.text) === Number(summary.z0.toPrecision(4)) && Number(zm0.text) === Number(summary.zm0.toPrecision(4)), `z0 ${z0.text}, zm0 ${zm0.text}; the API's ${summary.z0}, ${summary.zm0}`);
    const m = summary.q_peak_kPa / summary.p_at_q_peak_kPa;
    const phi = (Math.asin((3 * m) / (6 + m)) * 180) / Math.PI;
    const shown = await row(page, 'phi_peak_deg');
    check(shown.unit === '°' && Number(shown.text) === Number(phi.toPrecision(3)), `φ_peak ${shown.text} ${shown.unit}, from the API's q and p' at the peak ${phi}`);
    const energy = await row(page, 'energy_error');
    check(energy.unit === '%' && Number(energy.text) === Number((100 * summary.energy.relative_error).toPrecision(3)), `the energy error ${energy.text} ${energy.unit}, the API's ${summary.energy.relative_error}`);
    return `n0 ${n0.text} ${n0.unit}, steps ${steps.text} ${steps.unit}, z0 ${z0.text}, zm0 ${zm0.text}, φ_peak ${shown.text}°, energy error ${energy.text} %`;
}

/// The spec block: collapsed at first; open, the spec the API stores, with the form's fields.
async function checkSpec(page, spec, formValues) {
    check(!(await page.locator('#jp-spec-text').isVisible()), 'the spec is not collapsed at first');
    await page.click('#jp-spec summary');
    const shown = JSON.parse(await page.textContent('#jp-spec-text'));
    check(JSON.stringify(shown) === JSON.stringify(spec), 'the spec shown is not the one the API stores');
    const spheres = Number(formValues['sample.generate.spheres']);
    check(shown.name === formValues.name && shown.kind === 'drained' && shown.sample.generate.spheres === spheres && shown.axial_strain_max === formValues.axial_strain_max / 100,
        `the spec shown lacks the submitted fields: ${JSON.stringify({ name: shown.name, spheres: shown.sample?.generate?.spheres, axial_strain_max: shown.axial_strain_max })}`);
    await page.click('#jp-spec summary'); // closed again: the page as a reader leaves it
}

/// The column plotter: x = eps1, y = p_kPa of the main series; the axes span both columns.
async function checkPlotter(page, base, id) {
    await page.selectOption('#jp-series', 'main');
    await page.selectOption('#jp-x', 'eps1');
    await page.selectOption('#jp-y', 'p_kPa');
    await page.waitForFunction(() => document.getElementById('jp-chart').dataset.columns === 'eps1,p_kPa', null, { timeout: 10000 });
    const series = await getJson(base, `/api/jobs/${id}/series?name=main&columns=eps1,p_kPa`);
    const drawn = Number(await page.getAttribute('#jp-chart', 'data-total-points'));
    check(drawn === series.rows, `the plotter draws ${drawn} points, the series has ${series.rows} rows`);
    const scales = await page.evaluate(() => {
        const { x, y } = window.Chart.getChart(document.getElementById('jp-chart')).scales;
        return { xmin: x.min, xmax: x.max, ymin: y.min, ymax: y.max, xTitle: x.options.title.text, yTitle: y.options.title.text };
    });
    const [eps1, p] = series.data;
    const [xlo, xhi] = [100 * Math.min(...eps1), 100 * Math.max(...eps1)]; // ε1 in %
    const [ylo, yhi] = [Math.min(...p), Math.max(...p)];
    check(scales.xmin <= xlo && scales.xmax >= xhi && scales.ymin <= ylo && scales.ymax >= yhi,
        `the plotter's axes x ${scales.xmin} … ${scales.xmax}, y ${scales.ymin} … ${scales.ymax} do not span ε1 ${xlo} … ${xhi} %, p' ${ylo} … ${yhi} kPa`);
    check(scales.xTitle === 'ε1 [%]' && scales.yTitle === "p' [kPa]", `the plotter's axis titles "${scales.xTitle}", "${scales.yTitle}"`);
    await checkAxes(page, 'jp-chart', `job ${id} panel p' vs ε1`); // padding and round ticks, as every chart
    return `p' vs ε1: x ${scales.xmin.toPrecision(3)} … ${scales.xmax.toPrecision(3)} over ${xlo.toPrecision(3)} … ${xhi.toPrecision(3)} %, y ${scales.ymin.toPrecision(4)} … ${scales.ymax.toPrecision(4)} over ${ylo.toPrecision(4)} … ${yhi.toPrecision(4)} kPa`;
}

/// The drained test's panel: numbers, spec and plotter, as the API has them.
export async function checkJobPanel(page, base, id, formValues) {
    const text = await openPanel(page, id, 'done', 15);
    const job = await getJson(base, `/api/jobs/${id}`);
    check(/^Done/.test((await page.textContent('#jp-state')).trim()), `a done job's panel says "${await page.textContent('#jp-state')}"`);
    const numbers = await checkNumbers(page, job.summary);
    await checkSpec(page, job.spec, formValues);
    const plot = await checkPlotter(page, base, id);
    log(`job ${id}'s panel (${text.length} characters): ${numbers}; the spec as stored; ${plot}`);
}

/// A liquefied cyclic test's panel: "liquefied: yes" and why, N_liq and the softening onset's p'
/// and Δu as the API has them (to the digits shown).
export async function checkCyclicPanel(page, base, id) {
    await openPanel(page, id, 'done', 15);
    const s = (await getJson(base, `/api/jobs/${id}`)).summary;
    const liquefied = await row(page, 'liquefied');
    check(s.liquefied === true && /^yes: \S/.test(liquefied.text), `job ${id}: liquefied ${s.liquefied}, the panel "${liquefied.text}"`);
    const nLiq = await row(page, 'N_liq');
    check(nLiq.unit === 'cycles' && Number(nLiq.text) === Number(s.N_liq.toPrecision(4)), `the panel's N_liq ${nLiq.text} ${nLiq.unit}, the API's ${s.N_liq}`);
    const said = [`liquefied "${liquefied.text}"`, `N_liq ${nLiq.text}`];
    if (s.softening_onset) {
        for (const k of ['p_kPa', 'du_kPa']) {
            const r = await row(page, `softening_onset.${k}`);
            check(r.unit === 'kPa' && Number(r.text) === Number(s.softening_onset[k].toPrecision(4)), `the onset's ${k} ${r.text} ${r.unit}, the API's ${s.softening_onset[k]}`);
            said.push(`onset ${k} ${r.text} kPa`);
        }
    }
    log(`cyclic job ${id}'s panel: ${said.join(', ')}`);
}
