// The sample in 3D (three.js from npm, web/vendor/three): a job's spheres from its stored
// checkpoint or sample (GET /api/jobs/{id}/snapshot), coloured by a chosen field, and the contact
// force network as cylinders whose width follows the normal force; the same snapshot as VTK
// files for ParaView and OVITO. three.js is imported when the tab is first used, so the rest of
// the page works without it.
import { api } from './api.js';
import { el, fmt } from './dom.js';

const FIELDS = {
    radius: { label: 'radius [mm]', of: (s, k) => s.radius[k] * 1e3 },
    coordination: { label: 'coordination (contacts)', of: (s, k) => s.coordination[k] },
    mean_stress_kPa: { label: 'mean stress of the sphere [kPa]', of: (s, k) => s.mean_stress_kPa[k] },
};

/// Blue -> teal -> yellow (viridis' ends and middle), t in [0, 1].
function ramp(t) {
    const stops = [[0.267, 0.005, 0.329], [0.128, 0.567, 0.551], [0.993, 0.906, 0.144]];
    const u = Math.min(Math.max(t, 0), 1) * 2, i = Math.min(Math.floor(u), 1), f = u - i;
    return stops[i].map((c, k) => c + (stops[i + 1][k] - c) * f);
}

export class SampleView {
    constructor(root) {
        this.root = root;
        this.snapshot = null;
        root.replaceChildren(
            el('div', { class: 'card' },
                el('form', { class: 'inline sample-form', onsubmit: (e) => { e.preventDefault(); this.load(); } },
                    el('label', { for: 'sample-job' }, 'job '),
                    el('input', { id: 'sample-job', type: 'text', inputmode: 'numeric', size: 6 }),
                    el('label', { for: 'sample-field' }, ' colour by '),
                    el('select', { id: 'sample-field', onchange: () => this.render() },
                        Object.entries(FIELDS).map(([k, f]) => el('option', { value: k }, f.label))),
                    el('label', {}, el('input', { type: 'checkbox', id: 'sample-forces', checked: true, onchange: () => this.render() }), ' force network'),
                    el('button', { type: 'submit', class: 'small primary', id: 'sample-load' }, 'show')),
                el('p', { class: 'note', id: 'sample-note', 'aria-live': 'polite' }, 'A job\'s sample: its checkpoint while it runs, else the sample it made or started from. Drag to turn, wheel to zoom.'),
                el('p', { class: 'note', id: 'sample-links' })),
            el('div', { class: 'sample-box' }, el('canvas', { id: 'sample-canvas', role: 'img', 'aria-label': 'no sample shown yet' }),
                el('div', { id: 'sample-legend', class: 'note' })));
    }

    async load(id) {
        if (id) this.root.querySelector('#sample-job').value = String(id);
        const jobId = Number(this.root.querySelector('#sample-job').value);
        const note = this.root.querySelector('#sample-note');
        if (!Number.isInteger(jobId) || jobId <= 0) { note.textContent = 'Give a job id.'; return; }
        try {
            this.snapshot = await api.snapshot(jobId);
        } catch (e) {
            if (!e.status || e.status >= 500) throw e;
            note.textContent = e.message;
            return;
        }
        const s = this.snapshot;
        note.textContent = `job ${jobId}: ${s.spheres} spheres, ${s.contacts.count} contacts, from the ${s.source}`;
        const vtu = (part) => el('a', { href: `/api/jobs/${jobId}/snapshot?format=vtu&part=${part}`, download: `job-${jobId}-${part}.vtu` }, `${part}.vtu`);
        this.root.querySelector('#sample-links').replaceChildren('VTK for ParaView / OVITO: ', vtu('particles'), ' · ', vtu('contacts'));
        await this.render();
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
        if (this.group) { this.scene.remove(this.group); this.group.traverse((o) => o.geometry?.dispose()); }
        this.group = new T.Group();
        const n = s.spheres, pos = s.position;
        const field = FIELDS[this.root.querySelector('#sample-field').value];
        const values = Array.from({ length: n }, (_, k) => field.of(s, k));
        const lo = Math.min(...values), hi = Math.max(...values);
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
        let drawn = 0;
        if (showForces) drawn = this.addForces(T, s);
        this.scene.add(this.group);
        this.aim(s);
        this.frame();
        const canvas = this.renderer.domElement;
        canvas.dataset.spheres = String(n);
        canvas.dataset.forceLines = String(drawn);
        const text = `${n} spheres coloured by ${field.label} from ${fmt(lo)} to ${fmt(hi)}${showForces ? `, ${drawn} compressive contacts drawn as the force network` : ''}`;
        canvas.setAttribute('aria-label', 'the sample in 3D: ' + text);
        this.root.querySelector('#sample-legend').replaceChildren(
            el('span', { class: 'ramp' }), ` ${field.label}: ${fmt(lo)} (dark) to ${fmt(hi)} (yellow)` + (showForces ? ' · cylinder width ∝ normal force' : ''));
    }

    /// The force network: a cylinder per compressive contact, centre to centre, its radius
    /// proportional to the normal force (the largest: 40 % of the mean sphere radius).
    addForces(T, s) {
        const ct = s.contacts, fmax = Math.max(...ct.normal_force_N, 0);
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

    /// The camera on the cell's centre, far enough to see all of it.
    aim(s) {
        const h = s.cell; // row-major, columns are the edge vectors
        const cx = (h[0] + h[1] + h[2]) / 2, cy = (h[3] + h[4] + h[5]) / 2, cz = (h[6] + h[7] + h[8]) / 2;
        const size = Math.max(Math.hypot(h[0], h[3], h[6]), Math.hypot(h[1], h[4], h[7]), Math.hypot(h[2], h[5], h[8]));
        if (this.aimed === s) return;
        this.aimed = s;
        this.camera.near = size / 100;
        this.camera.far = size * 20;
        this.camera.position.set(cx + 1.6 * size, cy + 1.2 * size, cz + 2.0 * size);
        this.camera.updateProjectionMatrix();
        this.controls.target.set(cx, cy, cz);
        this.controls.update();
    }
}
