// The REST API of `vsl serve`, seen from the page. Every failure of the service has one shape,
// {"error": {"code", "message", "problems": [{"field", "message"}]}}; request() turns it into an
// ApiError so that a form can put each problem beside its field.

export class ApiError extends Error {
    constructor(status, code, message, problems) {
        super(message);
        this.status = status;
        this.code = code;
        this.problems = problems || [];
    }
}

/// What the page does when the service says 401 (auth.js: the read-only notice, the sign-in box).
export const hooks = { onUnauthorized: null };

/// fetch() with the service's error shape; answers parsed JSON, or text for other content types.
export async function request(method, path, { body, contentType } = {}) {
    const init = { method, headers: {} };
    if (body !== undefined) {
        init.body = typeof body === 'string' ? body : JSON.stringify(body);
        init.headers['Content-Type'] = contentType || 'application/json';
    }
    let res;
    try {
        res = await fetch(path, init);
    } catch (e) {
        throw new ApiError(0, 'unreachable', `the service does not answer (${e.message})`);
    }
    const type = res.headers.get('Content-Type') || '';
    const payload = type.includes('json') ? await res.json() : await res.text();
    if (!res.ok) {
        if (res.status === 401) hooks.onUnauthorized?.();
        const err = payload && payload.error;
        if (err) throw new ApiError(res.status, err.code, err.message, err.problems);
        throw new ApiError(res.status, 'http_' + res.status, `${method} ${path}: HTTP ${res.status}`);
    }
    return payload;
}

export const api = {
    health: () => request('GET', '/api/health'),
    submitJob: (spec) => request('POST', '/api/jobs', { body: spec }),
    checkJob: (spec) => request('POST', '/api/jobs?dry_run=true', { body: spec }),
    listJobs: (query = '') => request('GET', '/api/jobs' + query),
    job: (id) => request('GET', `/api/jobs/${id}`),
    cancelJob: (id) => request('DELETE', `/api/jobs/${id}`),
    series: (id, name, columns) =>
        request('GET', `/api/jobs/${id}/series?name=${encodeURIComponent(name)}` +
            `&columns=${columns.map(encodeURIComponent).join(',')}`),
    sample: (id) => request('GET', `/api/samples/${id}`),
    references: () => request('GET', '/api/references'),
    reference: (id) => request('GET', `/api/references/${id}`),
    uploadReference: (name, csv) =>
        request('POST', `/api/references?name=${encodeURIComponent(name)}`,
            { body: csv, contentType: 'text/csv' }),
    deleteReference: (id) => request('DELETE', `/api/references/${id}`),
    compare: (query) => request('GET', '/api/compare?' + query),
    campaigns: () => request('GET', '/api/campaigns'),
    campaign: (id) => request('GET', `/api/campaigns/${id}`),
    cancelCampaign: (id) => request('DELETE', `/api/campaigns/${id}`),
    submitCampaign: (spec) => request('POST', '/api/campaigns', { body: spec }),
    checkCampaign: (spec) => request('POST', '/api/campaigns?dry_run=true', { body: spec }),
    snapshot: (id) => request('GET', `/api/jobs/${id}/snapshot`),
    snapshots: (id) => request('GET', `/api/jobs/${id}/snapshots`),
    snapshotAt: (id, index) => request('GET', `/api/jobs/${id}/snapshots/${index}`),
    fabric: (id, index, plane) => request('GET', `/api/jobs/${id}/snapshots/${index}/fabric?plane=${plane}&bins=18`),
};
