// The adaptive campaigns in the web page's end-to-end test (e2e.mjs): the calibration form's
// default as the page presents it (its quick-run preset: 300 spheres, eta_r alone, 6 evaluations
// in batches of 2, as tests/service/test_calibration.cpp) against a "laboratory" reference made
// from the test's own drained job, after two field-named problems (a test too short for the
// reference, crossed bounds), and a small sample_target; their views are then checked against
// GET /api/campaigns/{id}: the state beside the job counts, the evaluation table's rows, the best
// evaluation's objective and parameters, the fitted-curve plots' reference and fit series, the
// probes and the answer.
import AxeBuilder from '@axe-core/playwright';
import path from 'node:path';
import { check, getJson, log } from './e2e_lib.mjs';

// The calibration form's quick run, as the spec the service stores (strains as fractions).
const CALIBRATION_DEFAULT = {
    budget: 6, batch: 2, draws: 1,
    states: { dense: { spheres: 300, target_porosity: 0.38, numerics: { inertial_number: 0.01, density_scale: 100 } } },
    test: { axial_strain_max: 0.02, numerics: { inertial_number: 0.005, records: 60 } },
};
const SAMPLE_TARGET_VALUES = { name: 'e2e sample target', 'generate.spheres': '300', 'target.n0': '0.40', 'target.n0_tolerance': '0.005', draws: '1', max_rounds: '4' };

async function submitForm(page, kind, values, firstBatch) {
    await page.click('nav [data-tab="campaigns"]');
    if (await page.inputValue('#c-kind') !== kind) await page.selectOption('#c-kind', kind);
    for (const [name, value] of Object.entries(values)) await page.fill(`#campaign-form [name="${name}"]`, value);
    return checkAndSubmit(page, kind, firstBatch);
}

async function checkAndSubmit(page, kind, firstBatch) {
    await page.click('#c-check');
    await page.locator('#c-status', { hasText: `valid: a first batch of ${firstBatch} jobs` }).waitFor({ timeout: 10000 });
    await page.click('#c-submit');
    await page.locator('#c-status', { hasText: /campaign \d+ queued/ }).waitFor({ timeout: 10000 });
    const id = Number((await page.textContent('#c-status')).match(/campaign (\d+) queued/)[1]);
    log(`${kind} campaign ${id} queued from the page`);
    return id;
}

/// A value the service refuses, typed into `input`: its problem stands beside that cell or
/// field (aria-invalid, described by the problem), and nothing is queued.
async function refusedBeside(page, base, input, value, pattern) {
    const field = page.locator(input).locator('xpath=ancestor::div[contains(@class, "field")][1]');
    await page.fill(input, value);
    await page.click('#c-check');
    await field.locator('.problem').filter({ hasText: pattern }).waitFor({ timeout: 10000 });
    check(await page.getAttribute(input, 'aria-invalid') === 'true', `${input} is not aria-invalid beside its problem`);
    const describedBy = await page.getAttribute(input, 'aria-describedby');
    check(describedBy && pattern.test(await page.textContent('#' + describedBy)), `${input} is not described by its problem`);
    const text = (await field.locator('.problem').textContent()).trim();
    check((await getJson(base, '/api/campaigns')).campaigns.every((c) => c.kind !== 'calibration'), `checking ${input} queued a calibration`);
    return text;
}

/// The quick-run preset's references: the newest stored one with eps1, q_kPa and eps_v ticked,
/// dense at 300 kPa, no other.
async function checkDefaultReference(page, ref) {
    const row = page.locator(`#cal-refs tr[data-ref="${ref}"]`);
    await row.waitFor({ timeout: 10000 });
    const ticked = await page.locator('#cal-refs input[type=checkbox]:checked').count();
    check(await row.locator('input[type=checkbox]').isChecked() && ticked === 1, `the default ticks ${ticked} references, not reference ${ref} alone`);
    const state = await row.locator('select').inputValue(), p0 = await row.locator('input[type=text]').inputValue();
    check(state === 'dense' && p0 === '300', `the default reference is ${state} at ${p0} kPa`);
}

/// The drained job's curves as a reference (through the page); the calibration form's default,
/// a preset visibly chosen; two values refused beside their fields; then the default as the page
/// presents it, submitted. Waits for its first evaluation on the page, which only the campaign
/// view's polling can bring.
export async function startCalibration(page, base, jobId, allow400) {
    const s = await getJson(base, `/api/jobs/${jobId}/series?columns=eps1,q_kPa,eps_v`);
    await page.click('nav [data-tab="references"]');
    await page.fill('#ref-name', 'e2e lab: drained');
    await page.fill('#ref-text', 'eps1 [-],q_kPa [kPa],eps_v [-]\n' + s.data[0].map((e, i) => `${e},${s.data[1][i]},${s.data[2][i]}`).join('\n') + '\n');
    // The status may still show an earlier upload's "stored as reference N" when it is read:
    // the id is the one the service lists under this name (a CI run under load named the
    // previous, unplottable reference).
    const before = await page.textContent('#ref-status');
    await page.click('#ref-upload');
    await page.locator('#ref-status', { hasText: /stored as reference \d+/ }).filter({ hasNotText: before || '\u0000' }).waitFor({ timeout: 10000 });
    const named = (await getJson(base, '/api/references')).references.filter((r) => r.name === 'e2e lab: drained');
    check(named.length === 1, `${named.length} references named "e2e lab: drained"`);
    const ref = named[0].id;

    await page.click('nav [data-tab="campaigns"]');
    await page.selectOption('#c-kind', 'calibration');
    const preset = await page.locator('#c-preset option:checked').textContent();
    check(/^quick run/.test(preset), `the calibration form opens on the preset "${preset}"`);
    await checkDefaultReference(page, ref);
    allow400(true);
    const short = await refusedBeside(page, base, '#campaign-form [name="test.axial_strain_max"]', '1', /reference \d+ runs to eps1/);
    log(`calibration form, a test to 1 %: "${short}"`);
    await page.selectOption('#c-preset', '0'); // the preset again: every field as it was
    await checkDefaultReference(page, ref);
    const crossed = await refusedBeside(page, base, '#cal-params input[data-col="min"]', '2', /must be below max/);
    log(`calibration form, eta_r's min above its max: "${crossed}"`);
    allow400(false);
    await page.selectOption('#c-preset', '0');
    await checkDefaultReference(page, ref);
    const id = await checkAndSubmit(page, 'calibration', 2);
    check(await page.locator('#campaign-form [aria-invalid]').count() === 0, 'fields stay aria-invalid after a valid check');
    const spec = (await getJson(base, `/api/campaigns/${id}`)).spec;
    const want = { ...CALIBRATION_DEFAULT, references: [{ id: ref, state: 'dense', p0_kPa: 300 }] };
    // the service stores objects with their keys sorted
    const sorted = (v) => JSON.stringify(v, (_, x) => (x && typeof x === 'object' && !Array.isArray(x) ? Object.fromEntries(Object.entries(x).sort()) : x));
    for (const [k, v] of Object.entries(want))
        check(sorted(spec[k]) === sorted(v), `the default's ${k} reached the service as ${JSON.stringify(spec[k])}, not ${JSON.stringify(v)}`);
    check(spec.parameters?.eta_r?.min === 0.05 && spec.parameters.eta_r.max === 1 && spec.parameters.eta_r.start === 0.8 && Object.keys(spec.parameters).length === 1,
        `the default's parameters reached the service as ${JSON.stringify(spec.parameters)}`);
    // the form opened it before its first batch ended (a job is a second or more); the
    // evaluations then appear without a click
    const first = await page.locator('#cal-evaluations').textContent({ timeout: 10000 });
    check(/^0 of 6 evaluations/.test(first), `the calibration opened at "${first}"`);
    await page.locator('#cal-evaluations', { hasText: /^[1-9]\d* of 6 evaluations/ }).waitFor({ timeout: 180000 });
    log(`calibration ${id}: the page shows "${await page.textContent('#cal-evaluations')}" by itself`);
    return id;
}

export async function startSampleTarget(page) {
    return submitForm(page, 'sample_target', SAMPLE_TARGET_VALUES, 2);
}

async function waitFinished(base, id, key, bound_s) {
    const deadline = Date.now() + bound_s * 1000;
    while (Date.now() < deadline) {
        const c = await getJson(base, `/api/campaigns/${id}`);
        if (c[key]?.finished || c.problem) return c;
        await new Promise((r) => setTimeout(r, 500));
    }
    throw new Error(`campaign ${id} (${key}) not finished after ${bound_s} s`);
}

async function openCampaign(page, id) {
    await page.click('nav [data-tab="campaigns"]');
    await page.click(`tr[data-campaign="${id}"] button`);
    await page.locator('#campaign-title', { hasText: `campaign ${id}:` }).waitFor({ timeout: 10000 });
}

const points = async (page, canvas) => JSON.parse((await page.getAttribute(canvas, 'data-points')) || '{}');

/// What the campaign's view says of its state against its job counts (no "failed" beside "6
/// done"), and the best evaluation's objective and parameter values as the API's.
async function checkStateAndBest(page, c) {
    const cal = c.calibration, counts = Object.entries(c.counts || {}).filter(([, n]) => n);
    check(c.state === 'done' && counts.length === 1 && counts[0][0] === 'done' && counts[0][1] === c.jobs.length,
        `the default calibration ended ${c.state} with jobs ${JSON.stringify(c.counts)}`);
    const summary = await page.textContent('#campaign-summary');
    check(summary === `calibration, done: ${c.jobs.length} done`, `the campaign reads "${summary}" for ${c.jobs.length} done jobs`);
    const state = await page.textContent('#cal-status .state');
    check(state === 'done', `the search reads "${state}" beside ${c.jobs.length} done jobs`);
    check(cal.best.eval !== null && cal.best.eval !== undefined, 'the API has no best evaluation');
    const head = await page.textContent('#cal-best-eval');
    const m = /^evaluation (\d+): objective ([-\d.e+]+)/.exec(head);
    check(m && Number(m[1]) === cal.best.eval, `the page's best reads "${head}", the API's is evaluation ${cal.best.eval}`);
    check(Math.abs(Number(m[2]) - cal.best.objective) <= 1e-3 * Math.abs(cal.best.objective), `the page's best objective ${m[2]}, the API's ${cal.best.objective}`);
    const bestEval = cal.evaluations.find((e) => e.eval === cal.best.eval);
    check(bestEval.state === 'done' && bestEval.objective === cal.best.objective, `evaluation ${cal.best.eval}: ${bestEval.state}, objective ${bestEval.objective}`);
    // the same evaluation's row in the table: its parameter values and objective as shown
    const names = Object.keys(cal.best.parameters);
    const cells = await page.locator(`#cal-evals tr[data-eval="${cal.best.eval}"] td`).allTextContents();
    names.forEach((n, k) => check(Math.abs(Number(cells[4 + k]) - bestEval.parameters[n]) <= 1e-3 * Math.abs(bestEval.parameters[n]), `the best row's ${n} reads ${cells[4 + k]}, the API's ${bestEval.parameters[n]}`));
    check(Math.abs(Number(cells[4 + names.length]) - cal.best.objective) <= 1e-3 * cal.best.objective, `the best row's objective reads ${cells[4 + names.length]}`);
    log(`calibration ${c.id}: "${summary}", the search "${state}"; best "${head}"`);
}

/// The calibration's view against the API once it has finished: rows, best, curves, sorting.
export async function checkCalibration(page, base, id, outDir, bound_s) {
    const c = await waitFinished(base, id, 'calibration', bound_s);
    check(!c.problem && c.state === 'done', `calibration ${id} ended ${c.state}: ${c.problem}`);
    const cal = c.calibration;
    await openCampaign(page, id);
    await checkStateAndBest(page, c);
    const rows = page.locator('#cal-evals tbody tr');
    check(await rows.count() === cal.evaluations.length, `the evaluation table has ${await rows.count()} rows, the API ${cal.evaluations.length} evaluations`);
    const best = await page.getAttribute('#cal-evals tr[data-best]', 'data-eval');
    check(Number(best) === cal.best.eval, `the table marks evaluation ${best} best, the API ${cal.best.eval}`);
    // the best evaluation's parameters are the report's best ones once the search has ended
    const bestEval = cal.evaluations.find((e) => e.eval === cal.best.eval);
    check(JSON.stringify(bestEval.parameters) === JSON.stringify(cal.best.parameters), `best.parameters ${JSON.stringify(cal.best.parameters)}, evaluation ${cal.best.eval}'s ${JSON.stringify(bestEval.parameters)}`);
    for (const [name, value] of Object.entries(cal.best.parameters)) {
        const row = page.locator(`#cal-best tr[data-param="${name}"]`);
        const shown = Number(await row.locator('td:nth-child(2)').textContent());
        check(Number(await row.getAttribute('data-value')) === value && Math.abs(shown - value) <= 1e-3 * Math.abs(value),
            `best ${name}: the page shows ${shown}, the API ${value}`);
    }
    const q = await points(page, '#cal-fit-q-0'), ev = await points(page, '#cal-fit-ev-0');
    const ref = cal.fitted[0].reference;
    check(q[`reference:${ref}`] > 0 && q[`fit:${ref}`] > 0 && ev[`reference:${ref}`] > 0 && ev[`fit:${ref}`] > 0,
        `the fitted curves lack a reference or fit series: q ${JSON.stringify(q)}, εv ${JSON.stringify(ev)}`);
    const ran = cal.evaluations.filter((e) => e.state === 'done').length;
    const objective = await points(page, '#cal-objective-eval'), wall = await points(page, '#cal-objective-wall');
    check(objective.objective === ran && wall.objective === ran, `the objective charts hold ${objective.objective} and ${wall.objective} points, ${ran} evaluations ran`);
    // sorted by objective, ascending (a header button; aria-sort says so)
    await page.click('#cal-evals button[data-sort="objective"]');
    const col = 5 + Object.keys(cal.best.parameters).length;
    const values = (await page.locator(`#cal-evals tbody td:nth-child(${col})`).allTextContents()).map(Number);
    check(values.every((v, i) => i === 0 || v >= values[i - 1]), `sorted by objective: ${values.join(', ')}`);
    check(await page.getAttribute('#cal-evals th:has(button[data-sort="objective"])', 'aria-sort') === 'ascending', 'the sorted column has no aria-sort');
    log(`calibration ${id}: ${values.length} evaluations on the page, best ${best} (${JSON.stringify(cal.best.parameters)}), fitted q ${JSON.stringify(q)}`);
    await page.locator('#campaign-detail').screenshot({ path: path.join(outDir, 'web-desktop-calibration.png') });
}

/// The sample target's view against the API: probes, the answer, whether it met the tolerance;
/// and an axe scan of it (the layout check scans the calibration's).
export async function checkSampleTarget(page, base, id, outDir, bound_s) {
    const c = await waitFinished(base, id, 'sample_target', bound_s);
    const st = c.sample_target;
    await openCampaign(page, id);
    await page.locator('#st-reached', { hasText: /within|not met/ }).waitFor({ timeout: 10000 });
    const rows = await page.locator('#st-points tbody tr').count();
    check(rows === st.points.length, `the probe table has ${rows} rows, the API ${st.points.length} probes`);
    check(await page.getAttribute('#st-reached', 'data-reached') === String(st.reached), `the page's reached differs from the API's ${st.reached}`);
    const nt = Number(await page.getAttribute('#st-best', 'data-target-porosity'));
    check(nt === st.best.target_porosity, `the page's answer n_t ${nt}, the API's ${st.best.target_porosity}`);
    const marked = await page.locator('#st-points tr[data-best]').getAttribute('data-round');
    check(Number(marked) === st.best.round, `the best probe marked is of round ${marked}, the API's ${st.best.round}`);
    const chart = await points(page, '#st-chart');
    check(chart.probes === st.points.filter((p) => Number.isFinite(p.n0_mean)).length, `the n0 chart holds ${chart.probes} probes`);
    const axe = await new AxeBuilder({ page }).include('#tab-campaigns').analyze();
    const bad = axe.violations.filter((v) => v.impact === 'serious' || v.impact === 'critical');
    check(bad.length === 0, 'axe-core on the sample target: ' + bad.map((v) => `${v.id}: ${v.nodes.slice(0, 3).map((n) => n.target.join(' ')).join('; ')}`).join(' | '));
    await page.locator('#campaign-detail').screenshot({ path: path.join(outDir, 'web-desktop-sample-target.png') });
    log(`sample target ${id}: ${rows} probes, reached ${st.reached}, n_t ${nt} -> n0 ${st.best.n0_mean}; axe clean`);
}
