// The program kind in the web page's end-to-end test (e2e.mjs, issue 39): the Run form's
// presets refuse a field out of range beside it (aria-invalid, described by its problem, nothing
// queued), and queue a small drained simple shear; its panel's plotter first shows tau against
// gamma12 over every row of the series, and its stage's numbers (and the job list's tau /
// sigma_v') are the API's to the digits shown. Each throws on what it finds wrong.
import { check, getJson, log, waitForJob } from './e2e_lib.mjs';
import { openPanel, row } from './e2e_panel.mjs';
import { checkAxes } from './e2e_plots.mjs';

const SHEAR_DONE_S = 240; // a guard: the workers may be busy with the campaign's tests
const input = (name) => `#job-form [name="${name}"]`;

/// A preset field typed out of range: refused as it loses focus and on submission, beside it.
async function checkRefused(page, base, name, value, allowed) {
    // the program jobs only: the campaigns started before queue their own jobs meanwhile
    const programs = async () => (await getJson(base, '/api/jobs?kind=program')).total;
    const before = await programs();
    const problem = page.locator(`#job-form .field[data-path="${name}"] .problem`);
    await page.fill(input(name), value);
    await page.press(input(name), 'Tab');
    await problem.filter({ hasText: allowed }).waitFor({ timeout: 10000 });
    check(await page.getAttribute(input(name), 'aria-invalid') === 'true', `${name} = ${value} is not aria-invalid`);
    const describedBy = await page.getAttribute(input(name), 'aria-describedby');
    check(describedBy && allowed.test(await page.textContent('#' + describedBy)), `${name} = ${value} is not described by its problem`);
    await page.click('#submit-job');
    await page.locator('#submit-status', { hasText: /problem/ }).waitFor({ timeout: 10000 });
    const after = await programs();
    check(after === before, `${name} = ${value} queued ${after - before} program job(s)`);
    const said = (await problem.textContent()).trim();
    log(`program preset, ${name} = ${value}: "${said}" beside it, aria-invalid, nothing queued`);
}

/// From the drained test's form (its sample fields kept across kinds): the custom stages as
/// pre-filled are valid, two preset fields are refused, then a simple shear to gamma12 =
/// `gammaPercent` % is queued. The form is left on it, so that the layout and axe checks and
/// the Run tab's screenshots see a program's form. Answers the job's id.
export async function submitSimpleShear(page, base, allow400, gammaPercent) {
    await page.selectOption('#f-kind', 'program');
    await page.waitForSelector('#f-program-preset');
    await page.selectOption('#f-program-preset', 'custom');
    const stages = JSON.parse(await page.inputValue('#f-stages'));
    await page.click('#check-job');
    await page.locator('#submit-status', { hasText: 'the spec is valid' }).waitFor({ timeout: 10000 });
    log(`custom stages as pre-filled (${stages.map((st) => st.name).join(', ')}): accepted by the service's check`);
    allow400(true); // chromium logs each 400 of a check as a console error
    await page.selectOption('#f-program-preset', 'cyclic_simple_shear');
    await page.fill(input('p0_kPa'), '300'); // the CSR's sigma_v0'
    await checkRefused(page, base, 'preset.csr', '5', /must be in \(0, 2\], got 5/);
    await page.fill(input('p0_kPa'), '');
    await page.selectOption('#f-program-preset', 'simple_shear');
    await checkRefused(page, base, 'preset.gamma12', '0', /must be in \(0, 1\], got 0/);
    await page.fill(input('name'), 'e2e simple shear');
    await page.fill(input('preset.gamma12'), String(gammaPercent));
    await page.click('#check-job');
    await page.locator('#submit-status', { hasText: 'the spec is valid' }).waitFor({ timeout: 10000 });
    check(await page.locator('#job-form [aria-invalid]').count() === 0, 'fields still aria-invalid after a valid check');
    allow400(false);
    await page.click('#submit-job');
    await page.locator('#submit-status', { hasText: /job \d+ queued/ }).waitFor({ timeout: 10000 });
    const id = Number((await page.textContent('#submit-status')).match(/job (\d+) queued/)[1]);
    const spec = (await getJson(base, `/api/jobs/${id}`)).spec;
    const stop = spec.stages?.[0]?.stop?.gamma12_above;
    check(spec.kind === 'program' && spec.stages.length === 1 && Math.abs(stop - gammaPercent / 100) < 1e-12,
        `the form's simple shear to ${gammaPercent} % reached the service as ${JSON.stringify(spec.stages)}`);
    log(`job ${id} queued through the form: the simple_shear preset, stored as its stage (gamma12_above ${stop})`);
    return id;
}

/// The simple shear's panel: the plotter's first plot is tau12 against gamma12 and spans both
/// columns of every row; the stage's numbers are the API's.
export async function checkSimpleShearPanel(page, base, id) {
    await waitForJob(page, base, id, SHEAR_DONE_S);
    await openPanel(page, id, 'done', 15);
    await page.waitForFunction(() => document.getElementById('jp-chart').dataset.columns === 'gamma12,s12_kPa', null, { timeout: 10000 });
    const series = await getJson(base, `/api/jobs/${id}/series?name=main&columns=gamma12,s12_kPa`);
    const drawn = Number(await page.getAttribute('#jp-chart', 'data-total-points'));
    check(series.rows > 2 && drawn === series.rows, `the plotter draws ${drawn} points, the series has ${series.rows} rows`);
    const scales = await page.evaluate(() => {
        const { x, y } = window.Chart.getChart(document.getElementById('jp-chart')).scales;
        return { xmin: x.min, xmax: x.max, ymin: y.min, ymax: y.max, xTitle: x.options.title.text, yTitle: y.options.title.text };
    });
    const [gamma, tau] = series.data;
    const [xlo, xhi] = [100 * Math.min(...gamma), 100 * Math.max(...gamma)]; // gamma12 in %
    const [ylo, yhi] = [Math.min(...tau), Math.max(...tau)];
    check(scales.xmin <= xlo && scales.xmax >= xhi && scales.ymin <= ylo && scales.ymax >= yhi,
        `the plotter's axes x ${scales.xmin} … ${scales.xmax}, y ${scales.ymin} … ${scales.ymax} do not span γ12 ${xlo} … ${xhi} %, τ12 ${ylo} … ${yhi} kPa`);
    check(scales.xTitle === 'γ12 [%]' && scales.yTitle === 'τ12 [kPa]', `the plotter's axis titles "${scales.xTitle}", "${scales.yTitle}"`);
    await checkAxes(page, 'jp-chart', `job ${id} panel τ12 vs γ12`);

    const stage = (await getJson(base, `/api/jobs/${id}`)).summary.stages['simple shear'];
    const key = (k) => `stages.simple shear.${k}`;
    const ratio = await row(page, key('tau12_over_s11'));
    check(ratio.unit === '-' && Number(ratio.text) === Number(stage.tau12_over_s11.toPrecision(4)), `the panel's τ/σ'v ${ratio.text}, the API's ${stage.tau12_over_s11}`);
    const peak = await row(page, key('tau12_over_s11_peak'));
    check(Number(peak.text) === Number(stage.tau12_over_s11_peak.toPrecision(4)) && Math.abs(stage.tau12_over_s11_peak) >= Math.abs(stage.tau12_over_s11),
        `the panel's peak τ/σ'v ${peak.text}, the API's ${stage.tau12_over_s11_peak} (end ${stage.tau12_over_s11})`);
    const tauEnd = await row(page, key('s12_kPa'));
    check(tauEnd.unit === 'kPa' && Number(tauEnd.text) === Number(stage.s12_kPa.toPrecision(4)), `the panel's τ ${tauEnd.text} ${tauEnd.unit}, the API's ${stage.s12_kPa}`);
    const gammaEnd = await row(page, key('gamma12'));
    check(gammaEnd.unit === '%' && Number(gammaEnd.text) === Number((100 * stage.gamma12).toPrecision(4)), `the panel's γ12 ${gammaEnd.text} ${gammaEnd.unit}, the API's ${stage.gamma12}`);
    const listed = (await page.textContent(`tr[data-job="${id}"] td.result`)).trim();
    check(listed === `τ/σ'v ${Number(stage.tau12_over_s11.toPrecision(3))}`, `the job list's result "${listed}", the API's τ/σ'v ${stage.tau12_over_s11}`);
    const ended = await row(page, key('ended_by'));
    check(stage.ended_by === 'gamma12_above' && ended.text.includes(stage.ended_by), `the stage ended by ${stage.ended_by}, the panel says "${ended.text}"`);
    log(`simple shear job ${id}'s panel: τ12 vs γ12, x ${scales.xmin.toPrecision(3)} … ${scales.xmax.toPrecision(3)} over ${xlo.toPrecision(3)} … ${xhi.toPrecision(3)} %, `
        + `y ${scales.ymin.toPrecision(4)} … ${scales.ymax.toPrecision(4)} over ${ylo.toPrecision(4)} … ${yhi.toPrecision(4)} kPa; τ/σ'v ${ratio.text}, τ ${tauEnd.text} kPa, γ12 ${gammaEnd.text} % at the end (${ended.text})`);
}
