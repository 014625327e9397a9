// The adaptive campaigns in the web page's end-to-end test (e2e.mjs): a reduced calibration
// (300 spheres, eta_r alone, 2 batches of 2 evaluations, as tests/service/test_calibration.cpp)
// against a "laboratory" reference made from the test's own drained job, and a small
// sample_target, both submitted with the campaign form (after a field-named problem), then their
// views checked against GET /api/campaigns/{id}: the evaluation table's rows, the best
// parameters, the fitted-curve plots' reference and fit series, the probes and the answer.
import AxeBuilder from '@axe-core/playwright';
import path from 'node:path';
import { check, getJson, log } from './e2e_lib.mjs';

// Small enough for a few minutes of two busy cores: one evaluation is one 300-sphere drained
// test to 2 % (its generation included).
const CALIBRATION_VALUES = { name: 'e2e calibration', budget: '4', batch: '2', draws: '1' };
const SAMPLE_TARGET_VALUES = { name: 'e2e sample target', 'generate.spheres': '300', 'target.n0': '0.40', 'target.n0_tolerance': '0.005', draws: '1', max_rounds: '4' };

async function submitForm(page, kind, values, firstBatch) {
    await page.click('nav [data-tab="campaigns"]');
    if (await page.inputValue('#c-kind') !== kind) await page.selectOption('#c-kind', kind);
    for (const [name, value] of Object.entries(values)) await page.fill(`#campaign-form [name="${name}"]`, value);
    await page.click('#c-check');
    await page.locator('#c-status', { hasText: `valid: a first batch of ${firstBatch} jobs` }).waitFor({ timeout: 10000 });
    await page.click('#c-submit');
    await page.locator('#c-status', { hasText: /campaign \d+ queued/ }).waitFor({ timeout: 10000 });
    const id = Number((await page.textContent('#c-status')).match(/campaign (\d+) queued/)[1]);
    log(`${kind} campaign ${id} queued from the page`);
    return id;
}

/// The drained job's curves as a reference (through the page), a calibration against a missing
/// one (its problem beside the references area), then the real one; waits for its first
/// evaluation on the page, which only the campaign view's polling can bring.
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
    const refs = '#campaign-form [name="references"]';
    const problem = page.locator('#campaign-form .field[data-path="references"] .problem');
    allow400(true);
    await page.fill(refs, JSON.stringify([{ id: 9999, state: 'dense', p0_kPa: 300 }]));
    await page.click('#c-check');
    await problem.filter({ hasText: /no stored reference/ }).waitFor({ timeout: 10000 });
    check(await page.getAttribute(refs, 'aria-invalid') === 'true', 'the references area is not aria-invalid after its problem');
    log(`calibration form, a missing reference: "${(await problem.textContent()).trim()}"`);
    allow400(false);
    await page.fill(refs, JSON.stringify([{ id: ref, state: 'dense', p0_kPa: 300 }]));
    const id = await submitForm(page, 'calibration', CALIBRATION_VALUES, 2);
    check(await page.getAttribute(refs, 'aria-invalid') === null, 'the references area stays aria-invalid');
    // the form opened it before its first batch ended (a job is a second or more); the
    // evaluations then appear without a click
    const first = await page.locator('#cal-evaluations').textContent({ timeout: 10000 });
    check(/^0 of 4 evaluations/.test(first), `the calibration opened at "${first}"`);
    await page.locator('#cal-evaluations', { hasText: /^[1-9]\d* of 4 evaluations/ }).waitFor({ timeout: 180000 });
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

/// The calibration's view against the API once it has finished: rows, best, curves, sorting.
export async function checkCalibration(page, base, id, outDir, bound_s) {
    const c = await waitFinished(base, id, 'calibration', bound_s);
    check(!c.problem && c.state === 'done', `calibration ${id} ended ${c.state}: ${c.problem}`);
    const cal = c.calibration;
    await openCampaign(page, id);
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
