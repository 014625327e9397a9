// End-to-end test of the web page: starts `vsl serve` on a fresh database, drives Debian's
// chromium (headless, through playwright-core) to submit a small drained test with the form
// (first an invalid one, whose problem must show beside its field, marked aria-invalid), and a
// small liquefaction campaign with the campaign form; waits for the test in the job list, opens
// it in the curve viewer, checks that the chart holds every row of the job's series, overlays
// uploaded references (one in %, converted) with their error metrics, exports its figure set
// (SVG, 300-dpi PNG), checks the campaign's liquefaction curve against the API, draws a sample
// in 3D (WebGL pixels, the slider over the drained test's snapshots, the colour scale fixed over
// them and per snapshot), runs the calibration form's default (its quick-run preset) to a
// finished best evaluation and a small sample target from the campaign form and checks their
// views against the API, and checks every tab at phone and desktop width
// (no overflow, axe-core). Fails on any page error, console error, error banner or empty chart.
// The checks of issue 23 are in e2e_checks.mjs, those of the adaptive campaigns in
// e2e_adaptive.mjs, the job panel's (a done and a failed job) in e2e_panel.mjs, the program
// kind's (a simple shear from the form's preset) in e2e_program.mjs.
//
//   node tests/web/e2e.mjs [--vsl build/vsl] [--web web] [--out build]
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { check, getJson, log, startService, waitForJob } from './e2e_lib.mjs';
import {
    checkCampaignCurve, checkFigureSet, checkLayoutAndAxe, checkPercentReference, checkSample3D, startCampaign, waitForCampaign,
} from './e2e_checks.mjs';
import { checkCalibration, checkSampleTarget, startCalibration, startSampleTarget } from './e2e_adaptive.mjs';
import { checkCyclicAxes, checkDrainedAxes } from './e2e_plots.mjs';
import { checkEmptyForm, checkJobList, checkSignIn, checkSweepRows, checkUnknownIds } from './e2e_pages.mjs';
import { checkCyclicPanel, checkFailedPanel, checkJobPanel, submitFailingJob } from './e2e_panel.mjs';
import { checkSimpleShearPanel, submitSimpleShear } from './e2e_program.mjs';

const CHROMIUM = '/usr/bin/chromium';
// Without these the closed network's refusals stall chromium's own background connections;
// SwiftShader gives the 3D view a WebGL context without a GPU.
const CHROMIUM_ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--enable-unsafe-swiftshader', '--use-angle=swiftshader',
    '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'];
// Bounds that stop a hung run (guards, not checks): the whole test, a job, the campaign.
const WHOLE_TEST_S = 560;
const JOB_DONE_S = 240;
const CAMPAIGN_DONE_S = 420;
const ADAPTIVE_DONE_S = 300;
// 300 spheres to 2 % axial strain: the demo's drained test, smaller (well under a minute here).
const FORM_VALUES = {
    'name': 'e2e drained',
    'sample.generate.spheres': '300',
    'sample.generate.target_porosity': '0.38',
    'sample.generate.adhesion_kPa': '0',
    'sample.generate.p0_kPa': '300',
    'sample.generate.numerics.inertial_number': '0.01',
    'sample.generate.numerics.density_scale': '100',
    'axial_strain_max': '2', // %
    'numerics.inertial_number': '0.005',
    'numerics.records': '60',
};

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const args = Object.fromEntries(process.argv.slice(2).reduce((pairs, a, i, all) =>
    (a.startsWith('--') ? [...pairs, [a.slice(2), all[i + 1]]] : pairs), []));
const vslBin = path.resolve(args.vsl || path.join(root, 'build/vsl'));
const webDir = path.resolve(args.web || path.join(root, 'web'));
const outDir = path.resolve(args.out || path.join(root, 'build'));
// --remote 1: the service as off loopback (--require-token): the page, read-only at first, says
// so and offers a sign-in box; the token the service prints, pasted there, is traded for a
// session cookie, and then the page works unchanged.
const remote = Boolean(args.remote);

function fail(message) {
    console.error('web e2e: FAIL: ' + message);
    process.exit(1);
}

if (!fs.existsSync(CHROMIUM)) fail(`${CHROMIUM} is missing: bash scripts/setup.sh installs Debian's chromium`);
if (!fs.existsSync(vslBin)) fail(`${vslBin} is missing: bash scripts/build.sh builds it`);
if (!fs.existsSync(path.join(webDir, 'vendor/chart.umd.min.js')))
    fail(`${webDir}/vendor/chart.umd.min.js is missing: bash scripts/build_web.sh installs it`);
let chromium;
try {
    ({ chromium } = await import('playwright-core'));
} catch (e) {
    fail(`playwright-core is not installed (bash scripts/build_web.sh runs npm ci in tests/web): ${e.message}`);
}

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'vsl-web-e2e-'));
let server = null, context = null, page = null;
const watchdog = setTimeout(() => { cleanup(); fail(`took longer than ${WHOLE_TEST_S} s`); }, WHOLE_TEST_S * 1000);

function cleanup() {
    if (server && server.exitCode === null) server.kill('SIGTERM');
}

/// An invalid value: the service's problem shows beside its field, marked and described.
async function checkInvalidField(page, base, allow400) {
    // as soon as the field loses focus (a dry run), before anything is submitted; the same on
    // submission
    allow400(); // chromium logs each 400 of a check as a console error
    const spheres = '#job-form input[name="sample.generate.spheres"]';
    const problem = page.locator('#job-form .field[data-path="sample.generate.spheres"] .problem');
    await page.fill(spheres, '-5');
    await page.press(spheres, 'Tab');
    await problem.filter({ hasText: /\S/ }).waitFor({ timeout: 10000 });
    log(`invalid spheres, on leaving the field: "${(await problem.textContent()).trim()}"`);
    check(/must be/.test(await problem.textContent()), 'the spheres problem does not say what is allowed');
    check(await page.getAttribute(spheres, 'aria-invalid') === 'true', 'the invalid field is not aria-invalid');
    const describedBy = await page.getAttribute(spheres, 'aria-describedby');
    check(describedBy && /must be/.test(await page.textContent('#' + describedBy)), 'the invalid field is not described by its problem');
    const queued = await getJson(base, '/api/jobs');
    check(queued.total === 0, `checking a field queued ${queued.total} job(s)`);
    await page.click('#submit-job');
    await page.locator('#submit-status', { hasText: /problem/ }).waitFor({ timeout: 10000 });
    check(/must be/.test(await problem.textContent()), 'the submission did not show the spheres problem');
}

/// The Fig. 13 preset picks the cyclic kind and fills the reading of docs/protocol.md, and the
/// service accepts the spec; the form goes back to the drained test the rest of the run uses.
async function checkFig13Preset(page, allow400) {
    await page.selectOption('#f-preset', { label: 'Fig. 13 (cyclic, loose)' });
    await page.waitForSelector('#job-form input[name="cyclic_stress_ratio"]');
    await page.fill('#job-form input[name="sample.generate.spheres"]', '300'); // required: no preset sets it
    const value = (name) => page.inputValue(`#job-form input[name="${name}"]`);
    check(await page.inputValue('#f-kind') === 'cyclic_undrained', `the Fig. 13 preset left the kind at ${await page.inputValue('#f-kind')}`);
    const filled = {
        cyclic_stress_ratio: await value('cyclic_stress_ratio'), q_cyc_kPa: await value('q_cyc_kPa'),
        p0_kPa: await value('p0_kPa'), n_t: await value('sample.generate.target_porosity'),
    };
    check(filled.cyclic_stress_ratio === '0.115' && filled.q_cyc_kPa === '' && filled.p0_kPa === '200' && filled.n_t === '0.4445',
        `the Fig. 13 preset filled ${JSON.stringify(filled)}`);
    await page.click('#check-job');
    await page.locator('#submit-status', { hasText: 'the spec is valid' }).waitFor({ timeout: 10000 });
    log(`the Fig. 13 preset: ${JSON.stringify(filled)}, accepted by the service's check`);
    // both amplitudes given: one problem, beside q_cyc, that says why; no false "unknown field"
    allow400(true);
    await page.fill('#job-form input[name="q_cyc_kPa"]', '46');
    await page.click('#check-job');
    const both = page.locator('#job-form .field[data-path="q_cyc_kPa"] .problem');
    await both.filter({ hasText: /\S/ }).waitFor({ timeout: 10000 });
    const problems = await page.locator('#job-form .field .problem').allTextContents();
    check(/exactly one/.test(await both.textContent()) && !problems.some((t) => /unknown field/.test(t)),
        `q_cyc and CSR both given: ${JSON.stringify(problems.filter((t) => t.trim()))}`);
    await page.fill('#job-form input[name="q_cyc_kPa"]', '');
    allow400(false);
    await page.selectOption('#f-kind', 'drained');
    await page.fill('#job-form input[name="p0_kPa"]', '');
    await page.selectOption('#f-preset', { label: 'Hostun RF dense' });
}

/// The curve viewer: every row of the job's series, strains in %, exports, references.
async function checkCurves(page, base, id, checkClean) {
    // The comparison view: the chart must hold every row of the job's series, strains in %.
    await page.click(`tr[data-job="${id}"] [data-action="plot"]`);
    const canvas = page.locator('#curve-chart');
    await page.waitForFunction((key) => JSON.parse(document.getElementById('curve-chart').dataset.points || '{}')[key] > 0,
        `job:${id}`, { timeout: 15000 });
    const series = await getJson(base, `/api/jobs/${id}/series?columns=eps1,q_kPa`);
    const plotted = JSON.parse(await canvas.getAttribute('data-points'))[`job:${id}`];
    log(`chart holds ${plotted} points of job ${id}; its series has ${series.rows} rows`);
    check(series.rows > 0, `job ${id} has an empty series`);
    check(plotted === series.rows, `the chart holds ${plotted} points, the series ${series.rows} rows`);
    const exported = await page.evaluate(() => ({
        csvRows: window.vslCharts['curve-chart'].csv().trim().split('\n').length - 1,
        png: window.vslCharts['curve-chart'].png().slice(0, 22),
        xmax: window.vslCharts['curve-chart'].chart.scales.x.max,
        ymin: window.vslCharts['curve-chart'].chart.scales.y.min,
    }));
    check(exported.csvRows === series.rows, `the CSV export has ${exported.csvRows} rows`);
    check(exported.png === 'data:image/png;base64,', 'the PNG export is not a PNG');
    const eps1Max = Math.max(...series.data[0]);
    check(Math.abs(exported.xmax - 100 * eps1Max) <= 0.05 * 100 * eps1Max, `the ε1 axis ends at ${exported.xmax}, not at ${100 * eps1Max} %`);
    const qMax = Math.max(...series.data[1]);
    check(exported.ymin >= -0.1 * qMax, `the q axis starts at ${exported.ymin} kPa for a q of at most ${qMax}`);
    check(/points/.test(await canvas.getAttribute('aria-label')), 'the chart has no text alternative');

    // A reference uploaded from the page (the job's curve, 10 % softer), overlaid with metrics;
    // the same in % gives the same error.
    const [eps1, q] = series.data;
    const rmsApi = await checkPercentReference(page, base, id, eps1, q);
    await page.click('nav [data-tab="curves"]');
    await page.locator('#viewer-refs input[type=checkbox]').first().check();
    const jobMetrics = page.locator(`#metrics tr[data-curve="job:${id}"] td:nth-child(2)`);
    await jobMetrics.waitFor({ timeout: 10000 });
    const rms = Number(await jobMetrics.textContent());
    log(`RMS of job ${id} against the % reference on the page: ${rms} kPa`);
    check(rms > 0 && Math.abs(rms - rmsApi) <= 1e-3 * rmsApi, `the page's RMS ${rms}, the API's ${rmsApi}`);
    const points = JSON.parse(await canvas.getAttribute('data-points'));
    check(points[`job:${id}`] === series.rows && Object.values(points).every((n) => n > 0), `chart datasets ${JSON.stringify(points)}`);
    await checkClean('curve viewer');
    await page.screenshot({ path: path.join(outDir, 'web-e2e.png'), fullPage: true });
    await checkDrainedAxes(page);
    await checkClean('drained plots');
}

async function run() {
    let base;
    ({ base, server } = await startService(vslBin, webDir, tmp, 2, remote ? ['--require-token'] : []));
    log(`service at ${base}`);
    context = await chromium.launchPersistentContext(path.join(tmp, 'profile'), {
        executablePath: CHROMIUM, headless: true, args: CHROMIUM_ARGS, viewport: { width: 1500, height: 950 },
        acceptDownloads: true,
    });
    page = context.pages()[0] || await context.newPage();
    page.on('dialog', (d) => d.accept()); // the confirmations of cancel and delete
    const errors = [];
    // HTTP statuses expected now: chromium logs each refused request as a console error (the
    // invalid submission's 400, an unknown job's 404, a write's 401 before signing in)
    const expected = new Set();
    const expect = (status, on) => (on ? expected.add(status) : expected.delete(status));
    page.on('pageerror', (e) => errors.push('page error: ' + e.message));
    page.on('console', (m) => {
        if (m.type() !== 'error') return;
        const status = /status of (\d+)/.exec(m.text());
        if (status && expected.has(Number(status[1]))) return;
        errors.push('console error: ' + m.text());
    });
    page.on('requestfailed', (r) => errors.push(`request failed: ${r.url()} ${r.failure()?.errorText}`));
    const checkClean = async (when) => {
        check(errors.length === 0, `${when}: ${errors.join('; ')}`);
        const banner = page.locator('#error-banner');
        check(await banner.isHidden(), `${when}: the page shows an error: ${await banner.textContent()}`);
    };

    if (remote) {
        // the page as anyone off loopback finds it first, then signed in with the printed token
        const url = fs.readFileSync(path.join(tmp, 'serve.log'), 'utf8').match(/http:\/\/\S+\/\?token=(\w+)/);
        check(url, 'the service printed no URL with its token');
        expect(401, true);
        await checkSignIn(page, base, url[1], checkClean);
        expect(401, false);
    }
    await page.goto(base + '/#run');
    await page.waitForSelector('#job-form input[name="sample.generate.spheres"]');
    await checkClean('page load');

    await checkEmptyForm(page, base);
    await checkClean('the empty form');
    await checkFig13Preset(page, (on) => expect(400, on));
    await checkInvalidField(page, base, () => expect(400, true));

    const campaignId = await startCampaign(page);
    // watched from now on, while the drained test runs beside it (two workers)
    const campaignDone = waitForCampaign(base, campaignId, CAMPAIGN_DONE_S);
    campaignDone.catch(() => {}); // awaited below; a failure is reported there
    const sampleTargetId = await startSampleTarget(page);
    await page.click('nav [data-tab="run"]');

    for (const [name, value] of Object.entries(FORM_VALUES)) await page.fill(`#job-form input[name="${name}"]`, value);
    await page.click('#check-job');
    await page.locator('#submit-status', { hasText: 'the spec is valid' }).waitFor({ timeout: 10000 });
    check(await page.locator('#job-form .field.invalid').count() === 0, 'fields still marked invalid after a valid check');
    check(await page.locator('#job-form [aria-invalid]').count() === 0, 'fields still aria-invalid after a valid check');
    expect(400, false);
    await page.click('#submit-job');
    await page.locator('#submit-status', { hasText: /job \d+ queued/ }).waitFor({ timeout: 10000 });
    const id = Number((await page.textContent('#submit-status')).match(/job (\d+) queued/)[1]);
    const spec = (await getJson(base, `/api/jobs/${id}`)).spec;
    check(spec.axial_strain_max === 0.02, `the form's 2 % reached the service as ${spec.axial_strain_max}`);
    log(`job ${id} queued through the form (2 % sent as ${spec.axial_strain_max})`);
    const failingId = await submitFailingJob(page); // fails beside the test; its panel is read below
    // on the drained test's sample fields, to 2 % of shear strain; its panel is read below
    const shearId = await submitSimpleShear(page, base, (on) => expect(400, on), 2);
    // a test that makes its own sample: the bar never goes back (waitForJob); that it rises
    // with the steps is tests/jobs/test_progress_share.cpp's (this job runs in a few seconds)
    const bar = await waitForJob(page, base, id, JOB_DONE_S);
    log(`job ${id}: the bar showed ${[...new Set(bar)].join(', ') || 'nothing'} % while running`);
    await checkClean('job list');
    const cell = (n) => page.locator(`tr[data-job="${id}"] td:nth-child(${n})`);
    check((await cell(3).textContent()) === FORM_VALUES.name, `the job list names the job "${await cell(3).textContent()}"`);
    const summary = (await getJson(base, `/api/jobs/${id}`)).summary;
    await page.locator(`tr[data-job="${id}"] td.result`, { hasText: /q_peak/ }).waitFor({ timeout: 10000 });
    const result = await page.locator(`tr[data-job="${id}"] td.result`).textContent();
    check(Math.abs(Number(result.match(/q_peak ([\d.]+)/)[1]) - summary.q_peak_kPa) <= 1e-3 * summary.q_peak_kPa, `the job list's result "${result}", the summary's q_peak ${summary.q_peak_kPa}`);
    check(/\d/.test(await cell(9).textContent()) && /\d+ s|min/.test(await cell(10).textContent()), 'the job list shows no start or duration');
    fs.mkdirSync(outDir, { recursive: true });
    await page.evaluate(() => window.scrollTo(0, 0)); // the job list sticks to the viewport
    await page.screenshot({ path: path.join(outDir, 'web-e2e-run.png'), fullPage: true });

    await checkCurves(page, base, id, checkClean);
    await checkFailedPanel(page, base, failingId);
    await checkJobPanel(page, base, id, FORM_VALUES);
    await checkClean('job panel');
    await checkSimpleShearPanel(page, base, shearId);
    await checkClean('simple shear panel');

    await checkSweepRows(page, base, (on) => expect(400, on));
    await checkClean('sweep form');
    // against the drained job's curves (a reference uploaded after the curve viewer's, which
    // compares with the first), running beside the next checks
    const calibrationId = await startCalibration(page, base, id, (on) => expect(400, on));
    await checkClean('calibration form');

    await checkFigureSet(page, id, outDir);
    await checkClean('figures');
    await checkUnknownIds(page, (on) => expect(404, on), checkClean);

    const campaign = await campaignDone;
    const liquefaction = await checkCampaignCurve(page, base, campaignId, outDir);
    await checkClean('campaign curve');
    await checkCyclicAxes(page, base, liquefaction);
    await checkClean('cyclic plots and figures');
    // left open: the Run tab's layout, axe scan and screenshots see a cyclic test's panel
    await checkCyclicPanel(page, base, (liquefaction.runs.find((r) => r.liquefied && r.softening_onset) || liquefaction.runs.find((r) => r.liquefied)).job_id);
    await checkClean('cyclic job panel');
    // a campaign's test stores its end state only; the drained test its start, 5 along and its end
    const cyclicId = campaign.jobs.find((j) => j.kind === 'cyclic_undrained').id;
    const cyclicSnapshots = (await getJson(base, `/api/jobs/${cyclicId}/snapshots`)).snapshots;
    check(cyclicSnapshots.length === 1 && cyclicSnapshots[0].end, `the campaign's test ${cyclicId} stored ${cyclicSnapshots.length} snapshots, not its end state only`);
    await checkSample3D(page, base, id);
    await checkClean('3D view');

    await checkSampleTarget(page, base, sampleTargetId, outDir, ADAPTIVE_DONE_S);
    await checkClean('sample target');
    // last, so that the layout and axe checks see the calibration's view on the campaigns tab
    await checkCalibration(page, base, calibrationId, outDir, ADAPTIVE_DONE_S);
    await checkClean('calibration');

    await checkJobList(page, base, campaignId);
    await checkClean('job list');
    await checkLayoutAndAxe(page, outDir, checkClean);
    await checkClean('layout and accessibility');
}

try {
    await run();
    log('PASS');
} catch (e) {
    const serveLog = path.join(tmp, 'serve.log');
    if (fs.existsSync(serveLog)) console.error('--- service log (last lines) ---\n' + fs.readFileSync(serveLog, 'utf8').split('\n').slice(-30).join('\n'));
    process.exitCode = 1;
    console.error('web e2e: FAIL: ' + e.message);
    if (page) {
        const shot = path.join(outDir, 'web-e2e-failed.png');
        await page.screenshot({ path: shot, fullPage: true }).catch(() => {});
        console.error(`web e2e: the page as it was: ${shot}`);
    }
} finally {
    clearTimeout(watchdog);
    if (context) await context.close().catch(() => {});
    cleanup();
    fs.rmSync(tmp, { recursive: true, force: true });
}
