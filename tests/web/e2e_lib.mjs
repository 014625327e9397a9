// Helpers of the web page's end-to-end test (e2e.mjs): checks, the log, the service's process,
// waiting for a job in the job list, and reading a download.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';

export const t0 = Date.now();
export const log = (m) => console.log(`web e2e [${((Date.now() - t0) / 1000).toFixed(1)} s] ${m}`);

export function check(condition, message) {
    if (!condition) throw new Error(message);
}

/// Starts `vsl serve` on a free port (with `extra` arguments); answers {base, process}.
export async function startService(vslBin, webDir, tmp, workers, extra = []) {
    const portFile = path.join(tmp, 'port');
    const serveLog = fs.openSync(path.join(tmp, 'serve.log'), 'w');
    const server = spawn(vslBin, ['serve', '--db', path.join(tmp, 'e2e.db'), '--port', '0', '--port-file', portFile,
        '--workers', String(workers), '--web', webDir, ...extra], { stdio: ['ignore', serveLog, serveLog] });
    for (let i = 0; i < 300; ++i) {
        if (server.exitCode !== null) break;
        const text = fs.existsSync(portFile) ? fs.readFileSync(portFile, 'utf8').trim() : '';
        if (text) return { base: `http://127.0.0.1:${text}`, server };
        await new Promise((r) => setTimeout(r, 100));
    }
    throw new Error('the service did not start');
}

export async function getJson(base, p) {
    const res = await fetch(base + p);
    check(res.ok, `GET ${p}: HTTP ${res.status}`);
    return res.json();
}

/// Waits until job `id` is done in the page's job list (the bound is a guard, not a check);
/// the bar it shows must never go back. Answers the percentages seen while it ran.
export async function waitForJob(page, base, id, bound_s) {
    const deadline = Date.now() + bound_s * 1000;
    let lastProgress = '';
    const seen = [];
    while (Date.now() < deadline) {
        const row = page.locator(`tr[data-job="${id}"]`);
        const state = await row.getAttribute('data-state');
        const progress = await row.locator('.pct').textContent();
        if (progress !== lastProgress) { log(`job ${id}: ${state} ${progress}`); lastProgress = progress; }
        const pct = parseFloat(progress);
        if (state === 'running' && Number.isFinite(pct)) {
            check(!seen.length || pct >= seen[seen.length - 1], `job ${id}: the bar went back from ${seen[seen.length - 1]} to ${pct} %`);
            seen.push(pct);
        }
        if (state === 'done') return seen;
        if (state === 'failed' || state === 'cancelled') {
            const job = await getJson(base, `/api/jobs/${id}`);
            throw new Error(`job ${id} ended ${state}: ${job.error}`);
        }
        await page.waitForTimeout(500);
    }
    throw new Error(`job ${id} was not done after ${bound_s} s`);
}

/// Clicks `selector` and answers the bytes of the download it starts.
export async function downloadOf(page, selector) {
    const [dl] = await Promise.all([page.waitForEvent('download', { timeout: 30000 }), page.click(selector)]);
    const file = await dl.path();
    return { name: dl.suggestedFilename(), bytes: fs.readFileSync(file) };
}

/// Width, height and horizontal/vertical pixels per metre (pHYs) of PNG bytes.
export function pngInfo(bytes) {
    const info = { width: bytes.readUInt32BE(16), height: bytes.readUInt32BE(20), ppm: null };
    for (let at = 8; at < bytes.length - 12;) {
        const len = bytes.readUInt32BE(at), type = bytes.toString('latin1', at + 4, at + 8);
        if (type === 'pHYs') info.ppm = [bytes.readUInt32BE(at + 8), bytes.readUInt32BE(at + 12), bytes[at + 16]];
        if (type === 'IDAT') break;
        at += 12 + len;
    }
    return info;
}
