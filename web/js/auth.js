// The token mode (`vsl serve --require-token`, or a service off loopback): anyone may read, but
// the service runs nothing (no job, no check of a spec, no upload) for a page that has not
// signed in. GET /api/health says whether a token is required; whether this page holds the
// session cookie (HttpOnly: script cannot read it) shows in a dry run's answer, 401 or not. A
// page that has not signed in says it is read-only and offers a sign-in box: the token pasted
// there goes to /?token=..., which the service trades for the session cookie.
import { api, ApiError, hooks } from './api.js';
import { el } from './dom.js';

export const session = { tokenRequired: false, readOnly: false };

/// The token in what was pasted: the token itself, or the whole URL the service printed.
function tokenOf(text) {
    const t = text.trim();
    const m = /[?&]token=([^&#\s]+)/.exec(t);
    return m ? decodeURIComponent(m[1]) : t;
}

async function signIn(input, status) {
    const token = tokenOf(input.value);
    if (!token) { status.textContent = 'paste the token first'; return; }
    status.textContent = 'signing in…';
    const url = '/?token=' + encodeURIComponent(token);
    // asked first by fetch (which follows the 303 to the page), for JSON, so that a wrong token
    // is said here rather than by the service's page; the page is then loaded from that URL
    const res = await fetch(url, { cache: 'no-store', headers: { Accept: 'application/json' } });
    if (res.ok) {
        await res.text(); // read to its end: a fetch cut by the navigation counts as failed
        location.assign(url);
        return;
    }
    let why = `HTTP ${res.status}`;
    try { why = (await res.json()).error?.message || why; } catch { /* not JSON: the status says it */ }
    status.textContent = res.status === 401 ? `not signed in: ${why}` : `could not sign in: ${why}`;
    input.select();
}

/// Shows (or hides) the read-only notice and the sign-in box in `box`.
export function showSignIn(box, readOnly = true) {
    session.readOnly = readOnly;
    document.body.dataset.session = readOnly ? 'read-only' : 'signed-in';
    box.hidden = !readOnly;
    if (!readOnly || box.childElementCount) return;
    const input = el('input', { id: 'signin-token', type: 'password', autocomplete: 'off', size: 34, 'aria-describedby': 'readonly-notice' });
    const status = el('span', { id: 'signin-status', class: 'note', 'aria-live': 'polite' });
    box.replaceChildren(
        el('p', { id: 'readonly-notice' }, el('strong', {}, 'Read-only. '),
            'This service runs nothing (no job, no check, no upload) until you sign in with its token: the URL it printed at start, or the file DB.token beside its database. Jobs, curves and figures can be looked at meanwhile.'),
        el('form', { id: 'signin-form', class: 'inline', onsubmit: (e) => { e.preventDefault(); signIn(input, status); } },
            el('label', { for: 'signin-token' }, 'token or URL '), input,
            el('button', { type: 'submit', class: 'small primary', id: 'signin-submit' }, 'sign in'), ' ', status));
}

/// Finds out whether this page may write, and says so; every later 401 shows the box again.
export async function probeSession(box) {
    hooks.onUnauthorized = () => showSignIn(box, true);
    const health = await api.health();
    session.tokenRequired = Boolean(health.token_required);
    if (!session.tokenRequired) { document.body.dataset.session = 'open'; return; }
    try {
        await api.checkJob({ kind: 'generate' });
    } catch (e) {
        if (e instanceof ApiError && e.status === 401) return; // the hook showed the box
        if (!(e instanceof ApiError) || e.status >= 500 || e.status === 0) throw e;
        // any other refusal of the spec: the request got past the token, so this page may write
    }
    showSignIn(box, false);
}
