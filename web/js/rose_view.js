// The rose of a snapshot's contact normals in a plane (GET /api/jobs/{id}/snapshots/{k}/fabric),
// drawn on a 2D canvas beside the 3D view: a bar per bin of direction for the fraction of the
// contacts (filled) and an outline for the fraction of the normal force, both mirrored through
// the centre (a normal and its opposite are one direction). A sheared sample's rose leans
// toward the loading axis; its anisotropy (F_aa - F_bb) / (F_aa + F_bb) says by how much.
import { el, fmt } from './dom.js';

const PLANES = { xy: 'x (axial) – y', xz: 'x (axial) – z', yz: 'y – z (lateral)' };

export class RoseView {
    /// `onPlane()` is called when the plane changes, for the owner to fetch the new rose.
    constructor(root, onPlane) {
        this.root = root;
        root.replaceChildren(
            el('div', { class: 'rose-head' },
                el('label', { for: 'rose-plane' }, 'contact normals in '),
                el('select', { id: 'rose-plane', onchange: () => onPlane() },
                    Object.entries(PLANES).map(([k, label]) => el('option', { value: k }, label)))),
            el('canvas', { id: 'rose-canvas', width: 260, height: 260, role: 'img', 'aria-label': 'no rose of contact normals yet' }),
            el('p', { class: 'note', id: 'rose-note' }, 'The fabric of the snapshot shown: filled, the fraction of contacts per 10° of direction; outlined, the fraction of the normal force.'));
    }

    plane() { return this.root.querySelector('#rose-plane').value; }

    clear(text) {
        const c = this.root.querySelector('#rose-canvas');
        c.getContext('2d').clearRect(0, 0, c.width, c.height);
        c.setAttribute('aria-label', text);
        c.dataset.contacts = '0';
    }

    draw(rose) {
        const c = this.root.querySelector('#rose-canvas');
        const g = c.getContext('2d');
        const w = c.width, h = c.height, cx = w / 2, cy = h / 2, rmax = Math.min(w, h) / 2 - 18;
        g.clearRect(0, 0, w, h);
        const top = Math.max(...rose.count_fraction, ...rose.force_fraction, 1e-12);
        g.strokeStyle = '#d0d5dd';
        g.lineWidth = 1;
        for (const f of [0.5, 1]) {
            g.beginPath();
            g.arc(cx, cy, rmax * f, 0, 2 * Math.PI);
            g.stroke();
        }
        const step = Math.PI / rose.bins;
        // the plane's first axis to the right, its second up (the canvas' y runs down)
        const wedge = (k, value, mirror) => {
            const a0 = k * step + (mirror ? Math.PI : 0), r = rmax * value / top;
            g.beginPath();
            g.moveTo(cx, cy);
            g.arc(cx, cy, r, -a0, -(a0 + step), true);
            g.closePath();
        };
        for (let k = 0; k < rose.bins; ++k) {
            for (const mirror of [false, true]) {
                wedge(k, rose.count_fraction[k], mirror);
                g.fillStyle = 'rgba(33, 145, 140, 0.75)';
                g.fill();
                wedge(k, rose.force_fraction[k], mirror);
                g.strokeStyle = '#8b1a1a';
                g.lineWidth = 1.5;
                g.stroke();
            }
        }
        const [a, b] = rose.plane;
        g.fillStyle = '#344054';
        g.font = '12px sans-serif';
        g.fillText(a, w - 12, cy - 4);
        g.fillText(b, cx + 4, 12);
        const text = `rose of ${rose.contacts} contact normals in the ${rose.plane} plane, anisotropy ${fmt(rose.anisotropy, 3)}`;
        c.setAttribute('aria-label', text);
        c.dataset.contacts = String(rose.contacts);
        c.dataset.anisotropy = String(rose.anisotropy);
        this.root.querySelector('#rose-note').textContent =
            `${rose.contacts} contacts; anisotropy (F${a}${a} − F${b}${b}) / (F${a}${a} + F${b}${b}) = ${fmt(rose.anisotropy, 3)}. Filled: fraction of contacts per ${fmt(rose.bin_deg, 3)}°; outlined: fraction of the normal force.`;
    }
}
