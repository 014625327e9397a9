// A job's numbers as a person reads them: the summary the worker wrote (jobs/element_test.cpp,
// jobs/generation.cpp, jobs/paths/cyclic.cpp, jobs/paths/program.cpp), the job row and the
// spec, turned into rows of {key, name, value, text, unit}. Only numbers that exist make a row: a generation job has no
// peak, a test on a stored sample may lack the sample's coordination, a failed job has neither.
import { duration, fmt } from './dom.js';

const isNum = (v) => typeof v === 'number' && Number.isFinite(v);

/// A row when `value` is a finite number; `scale` turns the stored value into the shown one
/// (fractions into %), `digits` the significant digits shown.
function num(key, name, value, unit, { scale = 1, digits = 4 } = {}) {
    if (!isNum(value)) return null;
    const shown = value * scale;
    return { key, name, value: shown, text: fmt(shown, digits), unit };
}

/// A count (steps, spheres, cycles) shown whole: no rounding to 4 digits hides a step.
function count(key, name, value, unit) {
    if (!isNum(value)) return null;
    return { key, name, value, text: String(Math.round(value)), unit };
}

/// The mobilised friction angle at the peak from M = q / p' there (triaxial compression):
/// sin φ = 3 M / (6 + M). None where p' is not positive or M is past the compression limit 3.
export function phiPeakDeg(q, p) {
    if (!isNum(q) || !isNum(p) || p <= 0) return null;
    const m = q / p, s = (3 * m) / (6 + m);
    if (m < 0 || s > 1) return null;
    return (Math.asin(s) * 180) / Math.PI;
}

// How a cyclic test was judged liquefied (jobs/paths/cyclic.cpp's liquefaction_criterion).
const CRITERIA = {
    p_ratio: "p' fell below the liquefaction ratio of p0",
    double_amplitude: 'the double-amplitude axial strain reached its limit',
    strain_runaway: 'ε1 ran away (beyond 30 %)',
};

/// The initial state of the sample: the summary's own numbers, else its sample's metadata.
function sampleRows(s, kind) {
    const meta = s.sample || {};
    const pick = (k) => (isNum(s[k]) ? s[k] : meta[k]);
    const micro = s.microstructure || meta.microstructure || {};
    // a generation job's own "steps" are the generation's (a run row); a test's are the test's,
    // its sample's generation steps are in the sample's metadata
    const genSteps = kind === 'generate' ? null : meta.steps;
    return [
        num('n0', 'porosity n0', pick('n0'), '-'),
        num('e0', 'void ratio e0', pick('e0'), '-'),
        num('z0', 'coordination number z0 = 2C/N', pick('z0'), '-'),
        num('zm0', "mechanical coordination zm0 (Thornton's, rattlers left out)", pick('zm0'), '-'),
        num('rattlers', 'rattlers (spheres without a contact)', micro.rattlers, '%', { scale: 100, digits: 3 }),
        count('spheres', 'spheres', pick('spheres'), ''),
        num('p0_kPa', "confining p'0", pick('p0_kPa'), 'kPa'),
        count('generation_steps', 'time steps of the generation', genSteps, 'steps'),
    ];
}

/// A monotonic test's peak and end.
function testRows(s) {
    return [
        num('q_peak_kPa', 'peak deviator stress q_peak', s.q_peak_kPa, 'kPa'),
        num('p_at_q_peak_kPa', "p' at the peak", s.p_at_q_peak_kPa, 'kPa'),
        num('eps1_at_q_peak', 'ε1 at the peak', s.eps1_at_q_peak, '%', { scale: 100 }),
        num('phi_peak_deg', 'mobilised friction angle at the peak φ_peak', phiPeakDeg(s.q_peak_kPa, s.p_at_q_peak_kPa), '°', { digits: 3 }),
        num('q_end_kPa', 'q at the end', s.q_end_kPa, 'kPa'),
        num('eps_v_end', 'εv at the end', s.eps_v_end, '%', { scale: 100 }),
        num('p_min_kPa', "lowest p' along the test", s.p_min_kPa, 'kPa'),
    ];
}

/// A cyclic test: liquefied or not (in words), N_liq, the softening onset and the instability.
function cyclicRows(s) {
    const rows = [
        num('cyclic_stress_ratio', 'cyclic stress ratio CSR', s.cyclic_stress_ratio, '-'),
        num('q_cyc_kPa', 'cyclic deviator amplitude q_cyc', s.q_cyc_kPa, 'kPa'),
    ];
    if (typeof s.liquefied === 'boolean')
        rows.push({ key: 'liquefied', name: 'liquefied', text: s.liquefied ? `yes: ${CRITERIA[s.liquefaction_criterion] || s.liquefaction_criterion || 'by its criterion'}` : 'no', unit: '' });
    rows.push(num('N_liq', 'cycles to liquefaction N_liq', s.N_liq, 'cycles'), num('cycles_run', 'cycles run', s.cycles_run, 'cycles'));
    for (const [key, what] of [['softening_onset', 'softening onset'], ['instability', 'instability']]) {
        const o = s[key];
        if (!o) continue;
        rows.push(num(`${key}.p_kPa`, `p' at the ${what}`, o.p_kPa, 'kPa'),
            num(`${key}.du_kPa`, `Δu at the ${what}`, o.du_kPa, 'kPa'),
            num(`${key}.cycle`, `cycle of the ${what}`, o.cycle, 'cycles'),
            num(`${key}.eps1`, `ε1 at the ${what}`, o.eps1, '%', { scale: 100 }));
    }
    return rows;
}

// How a program's stage ended (its `ended_by`: a stop condition's key, cycles or steps).
function endedText(key) {
    if (key === 'cycles') return 'its cycles were all run';
    if (key === 'steps') return "its budget of steps was spent";
    const m = /^(.*)_(abs_above|above|below)$/.exec(key || '');
    if (!m) return key || '';
    return `${m[1]} ${{ abs_above: 'reached in size', above: 'rose to its stop', below: 'fell to its stop' }[m[2]]} (${key})`;
}

/// A program's stage by stage (jobs/paths/program.cpp's summary): how it ended, where it ended,
/// and what its kind of test reads: K0 beside Jaky's, tau / sigma_v', CSR and N_liq. Keys are
/// "stages.NAME.KEY".
function stageGroups(s, spec) {
    const stages = Object.entries(s.stages || {}).sort(([, a], [, b]) => a.index - b.index);
    return stages.map(([name, st]) => {
        const key = (k) => `stages.${name}.${k}`;
        // a stage without shear (gamma12 held at 0 from the start) has no tau worth reading
        const sheared = isNum(st.gamma12) && st.gamma12 !== 0;
        // r_u is a pore pressure ratio: of a constant-volume (undrained) stage only
        const undrained = spec?.stages?.[st.index]?.drainage === 'constant_volume';
        const rows = [
            st.ended_by ? { key: key('ended_by'), name: 'ended by', text: endedText(st.ended_by), unit: '' } : null,
            num(key('K0'), "K0 = σ'h / σ'v at its end", st.K0, '-'),
            num(key('K0_jaky'), "Jaky's K0 = 1 − sin φ'", st.K0_jaky, '-'),
            num(key('K0_over_jaky'), "K0 over Jaky's", st.K0_over_jaky, '-'),
            num(key('phi_jaky_deg'), "φ' for which Jaky's K0 is the measured", st.phi_jaky_deg, '°', { digits: 3 }),
            num(key('CSR'), "cyclic stress ratio CSR = τ_cyc / σ'v0", st.CSR, '-'),
            st.cycles === undefined ? null : count(key('cycles'), 'cycles run', st.cycles, 'cycles'),
            // a cycling stage that did not liquefy has N_liq null: said in words
            'N_liq' in st ? (isNum(st.N_liq) ? num(key('N_liq'), 'cycles to liquefaction N_liq', st.N_liq, 'cycles')
                : { key: key('N_liq'), name: 'cycles to liquefaction N_liq', text: 'not liquefied', unit: '' }) : null,
            num(key('tau12_over_s11_peak'), "peak τ / σ'v", st.tau12_over_s11_peak, '-'),
            num(key('gamma12_at_peak'), 'γ12 at the peak', st.gamma12_at_peak, '%', { scale: 100 }),
            sheared ? num(key('tau12_over_s11'), "τ / σ'v = s12 / s11 at its end (critical, sheared far enough)", st.tau12_over_s11, '-') : null,
            num(key('s11_kPa'), "σ'v = s11 at its end", st.s11_kPa, 'kPa'),
            sheared ? num(key('s12_kPa'), 'τ = s12 at its end', st.s12_kPa, 'kPa') : null,
            sheared ? num(key('gamma12'), 'γ12 at its end', st.gamma12, '%', { scale: 100 }) : null,
            num(key('eps11'), 'ε11 at its end', st.eps11, '%', { scale: 100 }),
            undrained ? num(key('ru_11'), "r_u = 1 − σ'v / σ'v(start)", st.ru_11, '-', { digits: 3 }) : null,
            count(key('steps'), 'time steps', st.steps, 'steps'),
        ];
        return { title: `stage: ${name}`, rows };
    });
}

/// How the job ran: steps, time, the energy balance, the loading rate and the rotational inertia.
function runRows(job, s) {
    const spec = job.spec || {};
    const numerics = spec.numerics || {};
    const wall = isNum(job.started_ms) && isNum(job.finished_ms) ? (job.finished_ms - job.started_ms) / 1000 : null;
    const rows = [
        job.kind === 'generate' ? null : count('steps', 'time steps of the test', s.steps, 'steps'),
        num('max_stress_error', 'largest error of a held stress, of p0', s.max_stress_error, '%', { scale: 100, digits: 3 }),
        num('energy_error', 'energy balance error of the test', s.energy?.relative_error, '%', { scale: 100, digits: 3 }),
        num('generation_energy_error', 'energy balance error of the generation', s.generation_energy?.relative_error, '%', { scale: 100, digits: 3 }),
        num('consolidation_energy_error', 'energy balance error of the consolidation', s.consolidation_energy?.relative_error, '%', { scale: 100, digits: 3 }),
        isNum(wall) ? { key: 'wall_s', name: 'wall time', value: wall, text: duration(wall), unit: '' } : null,
        // a fixed strain rate, where given, overrides the inertial number (spec_schema.cpp)
        numerics.strain_rate > 0 ? num('strain_rate', 'loading rate: strain rate', numerics.strain_rate, '1/s')
            : num('inertial_number', 'loading rate: inertial number I', numerics.inertial_number, '-'),
        num('reference_strain_rate', 'strain rate of that I', s.reference_strain_rate, '1/s', { digits: 3 }),
        // the summary holds the scale used; the spec's 0 means "chosen by the engine"
        num('rotational_inertia_scale', 'rotational inertia scale used', isNum(s.rotational_inertia_scale) ? s.rotational_inertia_scale
            : (numerics.rotational_inertia_scale > 0 ? numerics.rotational_inertia_scale : null), '×'),
        num('dt', 'time step Δt', s.dt, 's', { digits: 3 }),
    ];
    if (job.kind === 'generate') rows.unshift(count('steps', 'time steps of the generation', s.steps, 'steps'));
    return rows;
}

/// The job's rows in groups [{title, rows}], empty groups left out.
export function summaryGroups(job) {
    const s = job.summary || {};
    const program = job.kind === 'program';
    const groups = [
        { title: 'sample', rows: sampleRows(s, job.kind) },
        // a program's q peak says little of a simple shear: its stages say what it measured
        { title: 'result', rows: job.kind === 'cyclic_undrained' ? cyclicRows(s) : job.kind === 'generate' || program ? [] : testRows(s) },
        ...(program ? stageGroups(s, job.spec) : []),
        { title: 'run', rows: runRows(job, s) },
    ];
    for (const g of groups) g.rows = g.rows.filter(Boolean);
    return groups.filter((g) => g.rows.length);
}

/// The reason a job did not finish, in words: its row's error text; a JSON error (from an
/// older worker) is read for its message rather than shown raw.
export function failureText(job) {
    let why = (job.error || '').trim();
    if (why.startsWith('{')) {
        try {
            const e = JSON.parse(why);
            why = e.error?.message || e.message || why;
        } catch { /* not JSON after all: the text as it is */ }
    }
    if (job.state === 'failed') return why ? `This job failed: ${why}` : 'This job failed; the service recorded no reason.';
    if (job.state === 'cancelled') return `This job was cancelled${why ? `: ${why}` : ' before it finished; its work so far was dropped.'}`;
    return '';
}
