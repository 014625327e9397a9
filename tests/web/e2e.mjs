// End-to-end test of the web page: starts `vsl serve` on a fresh database, drives Debian's
// chromium (headless, through playwright-core) to submit a small drained test with the form
// (first an invalid one, whose problem must show beside its field), waits for it in the job
// list, opens it in the curve viewer, checks that the chart holds every row of the job's series,
// overlays an uploaded reference with its error metrics, and saves a screenshot.
// Fails on any page error, console error, error banner or empty chart.
//
//   node tests/web/e2e.mjs [--vsl build/vsl] [--web web] [--out build]
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const CHROMIUM = '/usr/bin/chromium';
// Without these the closed network's refusals stall chromium's own background connections.
const CHROMIUM_ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync'];
const WHOLE_TEST_S = 240;
const JOB_DONE_S = 170;
// 300 spheres to 2 % axial strain: the demo's drained test, smaller (well under a minute here).
const FORM_VALUES = {
    'name': 'e2e drained',
    'sample.generate.spheres': '300',
    'sample.generate.target_porosity': '0.38',
    'sample.generate.adhesion_kPa': '0',
    'sample.generate.p0_kPa': '300',
    'sample.generate.numerics.inertial_number': '0.01',
    'sample.generate.numerics.density_scale': '100',
    'axial_strain_max': '0.02',
    'numerics.inertial_number': '0.005',
    'numerics.records': '60',
};

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const args = Object.fromEntries(process.argv.slice(2).reduce((pairs, a, i, all) =>
    (a.startsWith('--') ? [...pairs, [a.slice(2), all[i + 1]]] : pairs), []));
const vslBin = path.resolve(args.vsl || path.join(root, 'build/vsl'));
const webDir = path.resolve(args.web || path.join(root, 'web'));
const outDir = path.resolve(args.out || path.join(root, 'build'));
// --remote 1: the service as off loopback (--require-token): the page signs in through the URL
// the service prints, whose token it trades for a session cookie, and then works unchanged.
const remote = Boolean(args.remote);

function fail(message) {
    console.error('web e2e: FAIL: ' + message);
    process.exit(1);
}

function check(condition, message) {
    if (!condition) throw new Error(message);
}

const log = (m) => console.log(`web e2e [${((Date.now() - t0) / 1000).toFixed(1)} s] ${m}`);
const t0 = Date.now();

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

/// Starts the service on a free port; answers its base URL.
async function startService() {
    const portFile = path.join(tmp, 'port');
    const serveLog = fs.openSync(path.join(tmp, 'serve.log'), 'w');
    server = spawn(vslBin, ['serve', '--db', path.join(tmp, 'e2e.db'), '--port', '0', '--port-file', portFile,
        '--workers', '1', '--web', webDir, ...(remote ? ['--require-token'] : [])],
        { stdio: ['ignore', serveLog, serveLog] });
    for (let i = 0; i < 300; ++i) {
        if (server.exitCode !== null) break;
        const text = fs.existsSync(portFile) ? fs.readFileSync(portFile, 'utf8').trim() : '';
        if (text) return `http://127.0.0.1:${text}`;
        await new Promise((r) => setTimeout(r, 100));
    }
    throw new Error('the service did not start');
}

async function waitForJob(page, base, id) {
    const deadline = Date.now() + JOB_DONE_S * 1000;
    let lastProgress = '';
    while (Date.now() < deadline) {
        const row = page.locator(`tr[data-job="${id}"]`);
        const state = await row.getAttribute('data-state');
        const progress = await row.locator('.pct').textContent();
        if (progress !== lastProgress) { log(`job ${id}: ${state} ${progress}`); lastProgress = progress; }
        if (state === 'done') return;
        if (state === 'failed' || state === 'cancelled') {
            const job = await (await fetch(`${base}/api/jobs/${id}`)).json();
            throw new Error(`job ${id} ended ${state}: ${job.error}`);
        }
        await page.waitForTimeout(500);
    }
    throw new Error(`job ${id} was not done after ${JOB_DONE_S} s`);
}

async function run() {
    const base = await startService();
    log(`service at ${base}`);
    context = await chromium.launchPersistentContext(path.join(tmp, 'profile'), {
        executablePath: CHROMIUM, headless: true, args: CHROMIUM_ARGS, viewport: { width: 1500, height: 950 },
    });
    page = context.pages()[0] || await context.newPage();
    const errors = [];
    let expect400 = false; // the invalid submission's 400 is logged by chromium as a console error
    page.on('pageerror', (e) => errors.push('page error: ' + e.message));
    page.on('console', (m) => {
        if (m.type() !== 'error') return;
        if (expect400 && /status of 400/.test(m.text())) return;
        errors.push('console error: ' + m.text());
    });
    page.on('requestfailed', (r) => errors.push(`request failed: ${r.url()} ${r.failure()?.errorText}`));
    const checkClean = async (when) => {
        check(errors.length === 0, `${when}: ${errors.join('; ')}`);
        const banner = page.locator('#error-banner');
        check(await banner.isHidden(), `${when}: the page shows an error: ${await banner.textContent()}`);
    };

    if (remote) {
        const url = fs.readFileSync(path.join(tmp, 'serve.log'), 'utf8').match(/http:\/\/\S+\/\?token=\w+/);
        check(url, 'the service printed no URL with its token');
        await page.goto(url[0].replace(/^http:\/\/[^/]+/, base)); // 303 to / with the cookie
    }
    await page.goto(base + '/#run');
    await page.waitForSelector('#job-form input[name="sample.generate.spheres"]');
    await checkClean('page load');

    // An invalid value: the service's problem must show beside its field as soon as the field
    // loses focus (a dry run), before anything is submitted; the same on submission.
    expect400 = true; // chromium logs each 400 of a check as a console error
    const problem = page.locator('.field[data-path="sample.generate.spheres"] .problem');
    await page.fill('input[name="sample.generate.spheres"]', '-5');
    await page.press('input[name="sample.generate.spheres"]', 'Tab');
    await problem.filter({ hasText: /\S/ }).waitFor({ timeout: 10000 });
    log(`invalid spheres, on leaving the field: "${(await problem.textContent()).trim()}"`);
    check(/must be/.test(await problem.textContent()), 'the spheres problem does not say what is allowed');
    const queued = await (await fetch(`${base}/api/jobs`)).json();
    check(queued.total === 0, `checking a field queued ${queued.total} job(s)`);
    await page.click('#submit-job');
    await page.locator('#submit-status', { hasText: /problem/ }).waitFor({ timeout: 10000 });
    check(/must be/.test(await problem.textContent()), 'the submission did not show the spheres problem');

    for (const [name, value] of Object.entries(FORM_VALUES)) await page.fill(`input[name="${name}"]`, value);
    await page.click('#check-job');
    await page.locator('#submit-status', { hasText: 'the spec is valid' }).waitFor({ timeout: 10000 });
    check(await page.locator('.field.invalid').count() === 0, 'fields still marked invalid after a valid check');
    expect400 = false;
    await page.click('#submit-job');
    await page.locator('#submit-status', { hasText: /job \d+ queued/ }).waitFor({ timeout: 10000 });
    const id = Number((await page.textContent('#submit-status')).match(/job (\d+) queued/)[1]);
    check(await page.locator('.field.invalid').count() === 0, 'fields still marked invalid after a valid submission');
    log(`job ${id} queued through the form`);
    await waitForJob(page, base, id);
    await checkClean('job list');
    const nameCell = page.locator(`tr[data-job="${id}"] td:nth-child(3)`);
    check((await nameCell.textContent()) === FORM_VALUES.name, `the job list names the job "${await nameCell.textContent()}"`);
    fs.mkdirSync(outDir, { recursive: true });
    await page.evaluate(() => window.scrollTo(0, 0)); // the job list sticks to the viewport
    await page.screenshot({ path: path.join(outDir, 'web-e2e-run.png'), fullPage: true });

    // The comparison view: the chart must hold every row of the job's series.
    await page.click(`tr[data-job="${id}"] [data-action="plot"]`);
    const canvas = page.locator('#curve-chart');
    await page.waitForFunction((key) => JSON.parse(document.getElementById('curve-chart').dataset.points || '{}')[key] > 0,
        `job:${id}`, { timeout: 15000 });
    const series = await (await fetch(`${base}/api/jobs/${id}/series?columns=eps1,q_kPa`)).json();
    const plotted = JSON.parse(await canvas.getAttribute('data-points'))[`job:${id}`];
    log(`chart holds ${plotted} points of job ${id}; its series has ${series.rows} rows`);
    check(series.rows > 0, `job ${id} has an empty series`);
    check(plotted === series.rows, `the chart holds ${plotted} points, the series ${series.rows} rows`);
    const exported = await page.evaluate(() => ({
        csvRows: window.vslCharts['curve-chart'].csv().trim().split('\n').length - 1,
        png: window.vslCharts['curve-chart'].png().slice(0, 22),
    }));
    check(exported.csvRows === series.rows, `the CSV export has ${exported.csvRows} rows`);
    check(exported.png === 'data:image/png;base64,', 'the PNG export is not a PNG');

    // A reference uploaded from the page (the job's curve, 10 % softer), overlaid with metrics.
    const [eps1, q] = series.data;
    const csv = '# e2e reference\neps1 [-],q_kPa [kPa]\n' + eps1.map((e, i) => `${e},${0.9 * q[i]}`).join('\n') + '\n';
    await page.click('nav [data-tab="references"]');
    await page.fill('#ref-name', 'softer lab curve');
    await page.fill('#ref-text', csv);
    await page.click('#ref-upload');
    await page.locator('#ref-status', { hasText: /stored as reference/ }).waitFor({ timeout: 10000 });
    await page.click('nav [data-tab="curves"]');
    await page.locator('#viewer-refs input[type=checkbox]').first().check();
    const jobMetrics = page.locator(`#metrics tr[data-curve="job:${id}"] td:nth-child(2)`);
    await jobMetrics.waitFor({ timeout: 10000 });
    const rms = Number(await jobMetrics.textContent());
    log(`RMS of job ${id} against the reference: ${rms} kPa`);
    check(rms > 0, 'no error metric beside the compared curve');
    const points = JSON.parse(await canvas.getAttribute('data-points'));
    check(points[`job:${id}`] === series.rows && Object.values(points).every((n) => n > 0), `chart datasets ${JSON.stringify(points)}`);
    await checkClean('curve viewer');

    const shot = path.join(outDir, 'web-e2e.png');
    await page.screenshot({ path: shot, fullPage: true });
    log(`screenshot ${shot}`);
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
