// The page checks of issue 38 in the web page's end-to-end test (e2e.mjs): the Run form as it
// loads is refused, naming its empty required fields, and queues nothing; its placeholders look
// apart from typed values and its pre-filled rate is quasi-static; an unknown job id on the
// Figures, Sample 3D and Curves tabs is said beside the field, never raised; the token mode's
// read-only notice and sign-in box; the job list's actions in view at 1400 px, its filter, and
// its cards at phone width; a sweep's rows as a table whose cells carry the service's problems.
// Each throws on what it finds wrong.
import { check, getJson, log } from './e2e_lib.mjs';

/// The sweep form's rows: the preset's two as a table (a column per overridden field), a row
/// added (a copy of the last), an invalid value refused beside its cell, nothing queued.
export async function checkSweepRows(page, base, allow400) {
    await page.click('nav [data-tab="campaigns"]');
    await page.selectOption('#c-kind', 'sweep');
    const header = await page.locator('#sweep-rows thead input').evaluateAll((is) => is.map((i) => i.value));
    const cells = () => page.locator('#sweep-rows tbody input').evaluateAll((is) => is.map((i) => i.value));
    const first = await cells();
    check(JSON.stringify(header) === '["contact.mu_max"]' && JSON.stringify(first) === '["0.5","0.8"]', `the sweep's rows read ${JSON.stringify(header)}: ${JSON.stringify(first)}`);
    await page.click('#sweep-add-row');
    check(JSON.stringify(await cells()) === '["0.5","0.8","0.8"]', `a row added reads ${JSON.stringify(await cells())}`);
    allow400(true);
    const input = '#sweep-rows tbody tr:nth-child(2) input';
    await page.fill(input, '-1');
    await page.click('#c-check');
    const problem = page.locator('#sweep-rows tbody tr:nth-child(2) .problem');
    await problem.filter({ hasText: /must be in/ }).waitFor({ timeout: 10000 });
    check(await page.getAttribute(input, 'aria-invalid') === 'true', 'the sweep cell is not aria-invalid beside its problem');
    check((await getJson(base, '/api/campaigns')).campaigns.every((c) => c.kind !== 'sweep'), 'checking the sweep queued it');
    allow400(false);
    log(`sweep rows: ${JSON.stringify(header)} × ${first.length} rows, a row added; row 2's -1: "${(await problem.textContent()).trim()}"`);
}

/// Submitting the form as it loads: refused beside the required fields, nothing queued.
export async function checkEmptyForm(page, base) {
    const before = (await getJson(base, '/api/jobs')).total;
    await page.click('#submit-job');
    const status = page.locator('#submit-status', { hasText: /not submitted/ });
    await status.waitFor({ timeout: 10000 });
    const said = (await status.textContent()).trim();
    check(/spheres/.test(said) && /axial strain ε1 max/.test(said), `the refusal does not name the empty required fields: "${said}"`);
    for (const name of ['sample.generate.spheres', 'axial_strain_max']) {
        const input = `#job-form input[name="${name}"]`;
        check(await page.getAttribute(input, 'aria-invalid') === 'true', `the empty required ${name} is not marked invalid`);
        check(await page.getAttribute(input, 'aria-required') === 'true', `${name} is not marked required`);
        check(/required/.test(await page.textContent(`#job-form .field[data-path="${name}"] .problem`)), `no problem beside the empty ${name}`);
    }
    await page.waitForTimeout(500); // a submission would have been queued by now
    const after = (await getJson(base, '/api/jobs')).total;
    check(after === before, `the refused form queued ${after - before} job(s)`);
    // a default shown as a placeholder is styled apart from a typed value
    const look = await page.evaluate(() => {
        const input = document.querySelector('#job-form input[name="numerics.damping"]');
        const p = getComputedStyle(input, '::placeholder'), typed = getComputedStyle(input);
        return { empty: input.value, placeholder: input.placeholder, italic: p.fontStyle, colour: p.color, typedColour: typed.color };
    });
    check(look.empty === '' && look.placeholder !== '' && look.italic === 'italic' && look.colour !== look.typedColour,
        `a placeholder looks like a typed value: ${JSON.stringify(look)}`);
    const rate = Number(await page.inputValue('#job-form input[name="numerics.inertial_number"]'));
    const records = Number(await page.inputValue('#job-form input[name="numerics.records"]'));
    check(rate < 1e-3, `the pre-filled test rate I = ${rate} is not quasi-static (the help says below 1e-3)`);
    check(records * 0.01 / 0.2 >= 40, `${records} records leave ${records / 20} rows for the first 1 % of a 20 % test`);
    log(`the empty form: "${said}"; nothing queued (${after} jobs); placeholders ${look.italic} ${look.colour}; I = ${rate}, ${records} records`);
}

/// An unknown job id on the tabs that take one: a note, no page error, no banner.
export async function checkUnknownIds(page, allow404, checkClean) {
    allow404(true); // chromium logs each 404 as a console error
    await page.click('nav [data-tab="figures"]');
    await page.fill('#fig-jobs', '9999');
    await page.click('#fig-show');
    await page.locator('#fig-note', { hasText: 'no such job: 9999' }).waitFor({ timeout: 10000 });
    check(await page.locator('#fig-panels canvas').count() === 0, 'the Figures tab still shows panels of other jobs under "no such job"');
    await page.click('nav [data-tab="sample"]');
    await page.fill('#sample-job', '9999');
    await page.click('#sample-load');
    await page.locator('#sample-note', { hasText: /9999|no such|not found/i }).waitFor({ timeout: 10000 });
    const sampleNote = await page.textContent('#sample-note');
    await page.click('nav [data-tab="curves"]');
    await page.fill('#viewer-add-id', '9999');
    await page.press('#viewer-add-id', 'Enter');
    await page.locator('#viewer-notes', { hasText: 'job 9999: no such job' }).waitFor({ timeout: 10000 });
    await page.click('#viewer-jobs li[data-job="9999"] button');
    await page.waitForTimeout(300);
    allow404(false);
    await checkClean('unknown job ids');
    log(`unknown job 9999: Figures "no such job: 9999", Sample 3D "${sampleNote.trim()}", Curves "job 9999: no such job"; no page error`);
}

/// The token mode before signing in: the read-only notice and the sign-in box, a field check and
/// a submission that say to sign in (no page error, no "submitting…" left), a wrong token said
/// in words; then the right one pasted into the box signs the page in.
export async function checkSignIn(page, base, token, checkClean) {
    // the printed URL with a wrong token: a page saying so, with a box to paste the token
    const answer = await page.goto(base + '/?token=not-the-token');
    const page401 = (await page.textContent('body')).trim();
    check(answer.status() === 401 && /text\/html/.test(answer.headers()['content-type'] || ''),
        `a wrong token in the URL answers ${answer.status()} ${answer.headers()['content-type']}`);
    check(!/[{}]/.test(page401) && /not this service's/.test(page401) && await page.locator('input[name="token"]').isVisible(),
        `a wrong token in the URL shows "${page401.slice(0, 120)}"`);
    await page.goto(base + '/#run');
    await page.waitForSelector('body[data-session="read-only"]', { timeout: 10000 });
    const notice = (await page.textContent('#readonly-notice')).trim();
    check(/Read-only/.test(notice) && /token/.test(notice), `the read-only notice says "${notice}"`);
    check(await page.locator('#signin-token').isVisible(), 'no sign-in box');
    await page.fill('#job-form input[name="sample.generate.spheres"]', '300');
    await page.press('#job-form input[name="sample.generate.spheres"]', 'Tab'); // a field's check
    await page.fill('#job-form input[name="axial_strain_max"]', '2');
    await page.click('#submit-job');
    await page.locator('#submit-status', { hasText: /sign in/ }).waitFor({ timeout: 10000 });
    const status = await page.textContent('#submit-status');
    check(!/submitting/.test(status), `the submission stays at "${status}"`);
    check((await getJson(base, '/api/jobs')).total === 0, 'a job was queued before signing in');
    await page.fill('#signin-token', 'not-the-token');
    await page.click('#signin-submit');
    const wrong = page.locator('#signin-status', { hasText: /not signed in/ });
    await wrong.waitFor({ timeout: 10000 });
    const said = (await wrong.textContent()).trim();
    check(!/[{}]/.test(said) && /not this service's/.test(said), `a wrong token is answered with "${said}"`);
    check(page.url().startsWith(base + '/#run'), `a wrong token left the page for ${page.url()}`);
    await checkClean('read-only page');
    await page.fill('#signin-token', token);
    await page.click('#signin-submit');
    await page.waitForSelector('body[data-session="signed-in"]', { timeout: 15000 });
    check(await page.locator('#signin').isHidden(), 'the sign-in box stays after signing in');
    log(`read-only: "${notice.slice(0, 60)}…"; Submit said "${status.trim()}"; a wrong token: "${said}"; signed in from the box`);
}

/// The actions of each row of the job list: inside the window and inside the list's visible box.
async function actionsInView(page, width, tag) {
    const boxes = await page.evaluate(() => {
        const list = document.getElementById('job-list').getBoundingClientRect();
        return [...document.querySelectorAll('#job-rows td.actions > *')].map((a) => {
            const r = a.getBoundingClientRect();
            return { job: a.closest('tr').dataset.job, what: a.textContent, left: r.left, right: r.right, listLeft: list.left, listRight: list.right };
        });
    });
    check(boxes.length > 0, `${tag}: no action buttons in the job list`);
    for (const b of boxes)
        check(b.left >= 0 && b.right <= width && b.left >= b.listLeft - 0.5 && b.right <= b.listRight + 0.5,
            `${tag}: job ${b.job}'s "${b.what}" is at ${b.left.toFixed(0)} … ${b.right.toFixed(0)} px, out of the window (${width} px) or the list (${b.listLeft.toFixed(0)} … ${b.listRight.toFixed(0)})`);
    return boxes.length;
}

/// The job list at 1400 px with a long result: every action in view; its filter by campaign,
/// kind and state against the API; at 390 px, cards (nothing sideways) with their actions in view.
export async function checkJobList(page, base, campaignId) {
    await page.setViewportSize({ width: 1400, height: 900 });
    await page.click('nav [data-tab="run"]');
    await page.waitForSelector('#job-rows tr');
    // a result as long as a campaign's summary could make it, in every row
    await page.evaluate(() => { for (const td of document.querySelectorAll('#job-rows td.result')) { td.textContent = 'N_liq 12.5, onset p\' 139.3 kPa, '.repeat(8); td.title = td.textContent; } });
    const wide = await actionsInView(page, 1400, '1400 px, long results');
    const filterBy = async (campaign, kind, state) => {
        await page.fill('#jf-campaign', campaign);
        await page.selectOption('#jf-kind', kind);
        await page.selectOption('#jf-state', state);
        await page.press('#jf-campaign', 'Enter');
        const q = new URLSearchParams(Object.entries({ campaign, kind, state }).filter(([, v]) => v)).toString();
        const want = await getJson(base, `/api/jobs?${q}&order=desc&limit=50`);
        await page.waitForFunction((n) => document.querySelectorAll('#job-rows tr').length === n && /\(filtered\)|^\d+ jobs?$/.test(document.getElementById('jobs-total').textContent), want.jobs.length, { timeout: 10000 });
        const shown = await page.$$eval('#job-rows tr', (rows) => rows.map((r) => Number(r.dataset.job)));
        check(JSON.stringify(shown) === JSON.stringify(want.jobs.map((j) => j.id)), `filter ${q}: the list shows ${shown}, the API ${want.jobs.map((j) => j.id)}`);
        return shown.length;
    };
    const cyclicDone = await filterBy(String(campaignId), 'cyclic_undrained', 'done');
    const drained = await filterBy('', 'drained', '');
    check(cyclicDone >= 2 && drained >= 1, `the filters found ${cyclicDone} done cyclic jobs of campaign ${campaignId}, ${drained} drained`);
    await filterBy('', '', '');
    await page.setViewportSize({ width: 390, height: 844 });
    await page.waitForTimeout(300);
    const cards = await page.evaluate(() => {
        const list = document.getElementById('job-list');
        return { display: getComputedStyle(document.querySelector('#job-rows tr')).display, sideways: list.scrollWidth - list.clientWidth, header: getComputedStyle(document.querySelector('table.jobs thead')).display };
    });
    check(cards.display === 'block' && cards.header === 'none' && cards.sideways <= 0, `at 390 px the job list is no set of cards: ${JSON.stringify(cards)}`);
    const phone = await actionsInView(page, 390, '390 px');
    await page.setViewportSize({ width: 1400, height: 900 });
    log(`job list: ${wide} actions in view at 1400 px with long results; filters: ${cyclicDone} done cyclic of campaign ${campaignId}, ${drained} drained, as the API; cards at 390 px, ${phone} actions in view`);
}
