// The sample in 3D (three.js from npm, web/vendor/three): a job's stored snapshots along its test
// (GET /api/jobs/{id}/snapshots, one at a time from /snapshots/{k}) with a slider over them, the
// spheres coloured by a chosen field (displacement since the first snapshot, spin, coordination,
// mean stress, radius) and the contact force network as cylinders whose width follows the normal
// force, inside the periodic cell's outline with its axes; beside it the rose of contact normals
// (rose_view.js); the same snapshot as VTK files for ParaView and OVITO. The colour scale is one
// over all the job's snapshots (so that a colour means the same value along the slider) or each
// snapshot's own range, and the legend says which range is in use. three.js is imported
// when the tab is first used, so the rest of the page works without it.
import { api } from './api.js';
import { el, fmt } from './dom.js';
import { RoseView } from './rose_view.js';

const norm3 = (a, k) => Math.hypot(a[3 * k], a[3 * k + 1], a[3 * k + 2]);
const FIELDS = {
    displacement: { label: 'displacement since the first snapshot [mm]', of: (s, k) => norm3(s.displacement_m, k) * 1e3 },
    spin: { label: 'spin |ω| [rad/s]', of: (s, k) => s.spin_rad_s[k] },
    coordination: { label: 'coordination (contacts)', of: (s, k) => s.coordination[k] },
    mean_stress_kPa: { label: 'mean stress of the sphere [kPa]', of: (s, k) => s.mean_stress_kPa[k] },
    radius: { label: 'radius [mm]', of: (s, k) => s.radius[k] * 1e3 },
};
// the cell's axes as the engine names them: x is the axial direction of the element tests
const AXES = [[0xc0392b, 'x (axial, ε₁)'], [0x2e7d32, 'y'], [0x1f5fbf, 'z']];

/// Whether a job has a state to show in 3D: a stored snapshot, a checkpoint or a sample it made.
export function hasSnapshot(job) {
    return job.snapshots > 0 || job.has_checkpoint || job.has_sample;
}

/// Blue -> teal -> yellow (viridis' ends and middle), t in [0, 1].
function ramp(t) {
    const stops = [[0.267, 0.005, 0.329], [0.128, 0.567, 0.551], [0.993, 0.906, 0.144]];
    const u = Math.min(Math.max(t, 0), 1) * 2, i = Math.min(Math.floor(u), 1), f = u - i;
    return stops[i].map((c, k) => c + (stops[i + 1][k] - c) * f);
}

/// "snapshot 3 of 7 · ε₁ = 1.2 % · record 36", what the slider's place means.
function stepText(list, k) {
    const e = list.snapshots[k];
    const head = `snapshot ${k + 1} of ${list.count}`;
    if (e.record === null) return `${head} · ${e.source}`;
    const where = k === 0 ? ' (before loading)' : e.end ? ' (end of the test)' : '';
    // the reference cell's own eps1 is round-off (1e-16), not a strain to print
    const strain = Math.abs(e.axial_strain) < 1e-12 ? 0 : e.axial_strain;
    return `${head}${where} · ε₁ = ${fmt(100 * strain, 3)} % · t = ${fmt(e.time_s, 3)} s · record ${e.record}`;
}

export class SampleView {
    constructor(root) {
        this.root = root;
        this.snapshot = null;
        this.cache = new Map(); // "job/index" -> the snapshot's JSON, so the slider goes back fast
        this.ranges = new Map(); // "job/field" -> [lo, hi] over all the job's snapshots
        this.request = 0; // the latest show(): an older answer that lands later is dropped
        this.rose = null;
        const rose = el('div', { class: 'card rose-box', id: 'sample-rose' });
        root.replaceChildren(
            el('div', { class: 'card' },
                el('form', { class: 'inline sample-form', onsubmit: (e) => { e.preventDefault(); this.load(); } },
                    el('label', { for: 'sample-job' }, 'job '),
                    el('input', { id: 'sample-job', type: 'text', inputmode: 'numeric', size: 6 }),
                    el('label', { for: 'sample-field' }, ' colour by '),
                    el('select', { id: 'sample-field', onchange: () => this.render() },
                        Object.entries(FIELDS).map(([k, f]) => el('option', { value: k }, f.label))),
                    el('label', { for: 'sample-scale' }, ' scale '),
                    el('select', { id: 'sample-scale', onchange: () => this.render() },
                        el('option', { value: 'fixed' }, 'fixed over all snapshots'), el('option', { value: 'snapshot' }, 'per snapshot')),
                    el('label', {}, el('input', { type: 'checkbox', id: 'sample-forces', checked: true, onchange: () => this.render() }), ' force network'),
                    el('button', { type: 'submit', class: 'small primary', id: 'sample-load' }, 'show')),
                el('p', { class: 'note', id: 'sample-note', 'aria-live': 'polite' }, 'A job\'s sample: the snapshots its test stored (the one before loading, some along it, its end), else its checkpoint or the sample it made. Drag to turn, wheel to zoom.'),
                el('div', { class: 'sample-steps' },
                    el('label', { for: 'sample-slider' }, 'snapshot '),
                    el('input', { id: 'sample-slider', type: 'range', min: 0, max: 0, value: 0, step: 1, disabled: true, oninput: (e) => this.show(Number(e.target.value)) }),
                    el('span', { id: 'sample-step', class: 'note', 'aria-live': 'polite' }, 'no job shown')),
                el('p', { class: 'note', id: 'sample-links' })),
            el('div', { class: 'sample-row' },
                el('div', { class: 'sample-box' },
                    el('canvas', { id: 'sample-canvas', role: 'img', 'aria-label': 'no sample shown yet' }),
                    el('p', { id: 'sample-loading', class: 'sample-loading', role: 'status', hidden: true }, 'loading…'),
                    el('div', { id: 'sample-legend', class: 'note' })),
                rose));
        this.rose = new RoseView(rose, () => this.drawRose());
    }

    loading(text) {
        const box = this.root.querySelector('#sample-loading');
        box.hidden = !text;
        box.textContent = text || '';
        this.root.querySelector('#sample-canvas').dataset.loading = text ? '1' : '0';
    }

    async load(id) {
        if (id) this.root.querySelector('#sample-job').value = String(id);
        const jobId = Number(this.root.querySelector('#sample-job').value);
        const note = this.root.querySelector('#sample-note');
        if (!Number.isInteger(jobId) || jobId <= 0) { note.textContent = 'Give a job id.'; return; }
        const slider = this.root.querySelector('#sample-slider');
        this.loading(`loading the snapshots of job ${jobId}…`);
        let list;
        try {
            list = await api.snapshots(jobId);
        } catch (e) {
            this.loading(null);
            if (!e.status || e.status >= 500) throw e;
            note.textContent = e.message;
            return;
        }
        this.list = list;
        this.jobId = jobId;
        slider.max = String(this.list.count - 1);
        slider.disabled = this.list.count < 2;
        slider.value = String(this.list.count - 1);
        slider.setAttribute('aria-valuetext', stepText(this.list, this.list.count - 1));
        await this.show(this.list.count - 1);
    }

    /// Snapshot `index` of the loaded job: fetched (once), then drawn with its rose.
    async show(index) {
        const token = ++this.request, jobId = this.jobId, list = this.list;
        const key = `${jobId}/${index}`;
        this.root.querySelector('#sample-step').textContent = stepText(list, index);
        this.root.querySelector('#sample-slider').setAttribute('aria-valuetext', stepText(list, index));
        let s = this.cache.get(key);
        if (!s) {
            this.loading(`loading snapshot ${index + 1} of ${list.count}…`);
            try {
                s = await this.fetchSnapshot(jobId, index);
            } catch (e) {
                if (token === this.request) this.loading(null);
                if (!e.status || e.status >= 500) throw e;
                this.root.querySelector('#sample-note').textContent = e.message;
                return;
            }
        }
        if (token !== this.request) return;
        this.snapshot = s;
        this.index = index;
        const note = this.root.querySelector('#sample-note');
        note.textContent = `job ${jobId}: ${s.spheres} spheres, ${s.contacts.count} contacts, from the ${s.source}`;
        const vtu = (part) => el('a', { href: `/api/jobs/${jobId}/snapshots/${index}?format=vtu&part=${part}`, download: `job-${jobId}-${index}-${part}.vtu` }, `${part}.vtu`);
        this.root.querySelector('#sample-links').replaceChildren('This snapshot as VTK for ParaView / OVITO: ', vtu('particles'), ' · ', vtu('contacts'),
            ' · every snapshot and a .pvd series: ', el('code', {}, `vsl show ${jobId} --vtk DIR`));
        await this.render();
        await this.drawRose();
        if (token === this.request) this.loading(null);
    }

    async fetchSnapshot(jobId, index) {
        const key = `${jobId}/${index}`;
        if (!this.cache.has(key)) this.cache.set(key, await api.snapshotAt(jobId, index));
        return this.cache.get(key);
    }

    /// The range of `key` (a field of FIELDS) over every snapshot of the shown job that has it,
    /// each fetched once (the slider then finds them cached).
    async rangeOverAll(key) {
        const jobId = this.jobId, list = this.list, at = `${jobId}/${key}`;
        if (this.ranges.has(at)) return this.ranges.get(at);
        let lo = Infinity, hi = -Infinity;
        for (let k = 0; k < list.count; ++k) {
            this.loading(`the colour scale over all ${list.count} snapshots: ${k + 1}…`);
            const s = await this.fetchSnapshot(jobId, k);
            if (key === 'displacement' && !s.displacement_m) continue;
            for (let i = 0; i < s.spheres; ++i) { const v = FIELDS[key].of(s, i); lo = Math.min(lo, v); hi = Math.max(hi, v); }
        }
        this.ranges.set(at, [lo, hi]);
        return [lo, hi];
    }

    async drawRose() {
        if (!this.snapshot) return;
        const token = this.request;
        try {
            const rose = await api.fabric(this.jobId, this.index, this.rose.plane());
            if (token === this.request) this.rose.draw(rose);
        } catch (e) {
            if (!e.status || e.status >= 500) throw e;
            this.rose.clear(e.message);
        }
    }

    async setup() {
        if (this.three) return;
        this.three = await import('three');
        const { OrbitControls } = await import('../vendor/three/OrbitControls.js');
        const T = this.three;
        const canvas = this.root.querySelector('#sample-canvas');
        // preserveDrawingBuffer: the pixels stay readable after a frame (export, the e2e test)
        this.renderer = new T.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
        this.renderer.setPixelRatio(window.devicePixelRatio || 1);
        this.scene = new T.Scene();
        this.scene.background = new T.Color(0xffffff);
        this.camera = new T.PerspectiveCamera(35, 1, 1e-6, 10);
        this.scene.add(new T.AmbientLight(0xffffff, 0.6));
        const sun = new T.DirectionalLight(0xffffff, 1.6);
        sun.position.set(1, 2, 3);
        this.camera.add(sun);
        this.scene.add(this.camera);
        this.controls = new OrbitControls(this.camera, canvas);
        this.controls.addEventListener('change', () => this.frame());
        new ResizeObserver(() => this.frame()).observe(canvas.parentElement);
    }

    frame() {
        if (!this.renderer) return;
        const canvas = this.renderer.domElement;
        const w = canvas.parentElement.clientWidth, h = canvas.parentElement.clientHeight;
        if (canvas.width !== Math.round(w * this.renderer.getPixelRatio())) {
            this.renderer.setSize(w, h, false);
            this.camera.aspect = w / Math.max(h, 1);
            this.camera.updateProjectionMatrix();
        }
        this.renderer.render(this.scene, this.camera);
    }

    async render() {
        const s = this.snapshot;
        if (!s) return;
        await this.setup();
        const T = this.three;
        const n = s.spheres, pos = s.position;
        // the snapshot of a job's latest state (/snapshot) has no displacement: by radius then
        const choice = this.root.querySelector('#sample-field').value;
        const key = choice === 'displacement' && !s.displacement_m ? 'radius' : choice;
        const field = FIELDS[key];
        const values = Array.from({ length: n }, (_, k) => field.of(s, k));
        let lo = Infinity, hi = -Infinity;
        for (const v of values) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
        const fixed = this.root.querySelector('#sample-scale').value === 'fixed' && this.list?.count > 1;
        if (fixed) {
            const token = this.request, loadingBefore = !this.root.querySelector('#sample-loading').hidden;
            [lo, hi] = await this.rangeOverAll(key);
            if (!loadingBefore) this.loading(null);
            if (token !== this.request || s !== this.snapshot) return; // the slider moved on meanwhile
        }
        if (this.group) { this.scene.remove(this.group); this.group.traverse((o) => o.geometry?.dispose()); }
        this.group = new T.Group();
        const showForces = this.root.querySelector('#sample-forces').checked;
        const spheres = new T.InstancedMesh(new T.SphereGeometry(1, 18, 12),
            new T.MeshLambertMaterial({ transparent: showForces, opacity: showForces ? 0.35 : 1 }), n);
        const m = new T.Matrix4(), c = new T.Color();
        for (let k = 0; k < n; ++k) {
            const r = s.radius[k];
            m.makeScale(r, r, r).setPosition(pos[3 * k], pos[3 * k + 1], pos[3 * k + 2]);
            spheres.setMatrixAt(k, m);
            spheres.setColorAt(k, c.setRGB(...ramp(hi > lo ? (values[k] - lo) / (hi - lo) : 0.5)));
        }
        this.group.add(spheres);
        this.addCell(T, s.cell);
        let drawn = 0;
        if (showForces) drawn = this.addForces(T, s);
        this.scene.add(this.group);
        this.aim(s);
        this.frame();
        const canvas = this.renderer.domElement;
        const scale = fixed ? 'fixed' : 'snapshot';
        Object.assign(canvas.dataset, { spheres: String(n), forceLines: String(drawn), index: String(this.index ?? 0), legendMin: String(lo), legendMax: String(hi), field: choice, scale });
        const over = fixed ? `one scale over all ${this.list.count} snapshots` : "this snapshot's range";
        const text = `${n} spheres coloured by ${field.label} from ${fmt(lo)} to ${fmt(hi)} (${over})${showForces ? `, ${drawn} compressive contacts drawn as the force network` : ''}, in the periodic cell's outline`;
        canvas.setAttribute('aria-label', 'the sample in 3D: ' + text);
        const axes = AXES.map(([colour, name]) => el('span', { class: 'axis', style: `color: #${colour.toString(16).padStart(6, '0')}` }, name));
        this.root.querySelector('#sample-legend').replaceChildren(
            el('span', { class: 'ramp' }), ' ', el('span', { id: 'sample-legend-range' }, `${field.label}: ${fmt(lo)} (dark) to ${fmt(hi)} (yellow), ${over}`),
            showForces ? ' · cylinder width ∝ normal force' : '', el('br'), 'axes: ', ...axes.flatMap((a, k) => (k ? [' · ', a] : [a])), ' · grey: the periodic cell');
    }

    /// The periodic cell: the parallelepiped of its edge vectors (the columns of H, row-major
    /// here) from the origin, and its axes as arrows along x, y, z beside that corner.
    addCell(T, h) {
        const e = [0, 1, 2].map((c) => new T.Vector3(h[c], h[3 + c], h[6 + c]));
        const corners = [];
        for (let k = 0; k < 8; ++k) {
            const p = new T.Vector3();
            e.forEach((v, a) => { if (k & (1 << a)) p.add(v); });
            corners.push(p);
        }
        const points = [];
        for (let k = 0; k < 8; ++k)
            for (let a = 0; a < 3; ++a)
                if (!(k & (1 << a))) points.push(corners[k], corners[k | (1 << a)]);
        this.group.add(new T.LineSegments(new T.BufferGeometry().setFromPoints(points), new T.LineBasicMaterial({ color: 0x667085 })));
        const size = Math.min(...e.map((v) => v.length()));
        // a little outside the origin's corner, so that the arrows do not lie on the cell's edges
        const foot = new T.Vector3(-0.12 * size, -0.12 * size, -0.12 * size);
        AXES.forEach(([colour], a) => {
            const dir = new T.Vector3(a === 0 ? 1 : 0, a === 1 ? 1 : 0, a === 2 ? 1 : 0);
            const arrow = new T.ArrowHelper(dir, foot, 0.5 * size, colour, 0.15 * size, 0.08 * size);
            // drawn over the spheres: the origin is the corner that the camera sees through them;
            // "transparent" puts them in the pass after the (translucent) spheres, last by order
            for (const part of [arrow.line, arrow.cone]) {
                Object.assign(part.material, { depthTest: false, depthWrite: false, transparent: true });
                part.renderOrder = 10;
            }
            this.group.add(arrow);
        });
    }

    /// The force network: a cylinder per compressive contact, centre to centre, its radius
    /// proportional to the normal force (the largest: 40 % of the mean sphere radius).
    addForces(T, s) {
        const ct = s.contacts;
        let fmax = 0;
        for (const f of ct.normal_force_N) fmax = Math.max(fmax, f);
        if (!(fmax > 0)) return 0;
        const rMean = s.radius.reduce((a, b) => a + b, 0) / s.radius.length;
        const idx = ct.normal_force_N.map((f, k) => (f > 0 ? k : -1)).filter((k) => k >= 0);
        const bars = new T.InstancedMesh(new T.CylinderGeometry(1, 1, 1, 8), new T.MeshLambertMaterial({ color: 0x8b1a1a }), idx.length);
        const up = new T.Vector3(0, 1, 0), dir = new T.Vector3(), q = new T.Quaternion(), m = new T.Matrix4();
        idx.forEach((k, slot) => {
            const i = ct.i[k], p = s.position;
            dir.set(ct.branch[3 * k], ct.branch[3 * k + 1], ct.branch[3 * k + 2]);
            const len = dir.length();
            const w = 0.4 * rMean * (ct.normal_force_N[k] / fmax);
            q.setFromUnitVectors(up, dir.clone().normalize());
            m.compose(new T.Vector3(p[3 * i] + dir.x / 2, p[3 * i + 1] + dir.y / 2, p[3 * i + 2] + dir.z / 2), q, new T.Vector3(w, len, w));
            bars.setMatrixAt(slot, m);
        });
        this.group.add(bars);
        return idx.length;
    }

    /// The camera on the cell's centre, far enough to see all of it; aimed once per job, so
    /// that the slider keeps the view the user turned to.
    aim(s) {
        if (this.aimed === this.jobId && this.jobId !== undefined) return;
        this.aimed = this.jobId;
        const h = s.cell; // row-major, columns are the edge vectors
        const cx = (h[0] + h[1] + h[2]) / 2, cy = (h[3] + h[4] + h[5]) / 2, cz = (h[6] + h[7] + h[8]) / 2;
        const size = Math.max(Math.hypot(h[0], h[3], h[6]), Math.hypot(h[1], h[4], h[7]), Math.hypot(h[2], h[5], h[8]));
        this.camera.near = size / 100;
        this.camera.far = size * 20;
        this.camera.position.set(cx + 1.6 * size, cy + 1.2 * size, cz + 2.0 * size);
        this.camera.updateProjectionMatrix();
        this.controls.target.set(cx, cy, cz);
        this.controls.update();
    }
}
