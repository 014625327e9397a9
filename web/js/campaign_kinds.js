// What the campaign form (campaign_form.js) shows for each kind of campaign: its fields (as the
// job form's, a dotted path each), its JSON areas (a sweep's base), and its presets: the
// first, a quick run, is what the fields hold when the kind is picked (small enough to run in
// minutes on a laptop), the others are the specs a document gives (the paper's Fig. 15,
// docs/calibration.md). A calibration's states, references and parameters are rows of fields of
// their own (calibration_form.js), as are a sweep's rows (sweep_form.js). The service validates;
// nothing here checks.

const NAME = { path: 'name', label: 'name', unit: '', value: '' };
const GENERATION_NUMERICS = [
    { path: 'inertial_number', label: 'generation inertial number', unit: '-', value: 3e-4, help: 'the packing is converged from about 3e-4 on (docs/protocol/generation_rate.md); 0.01 leaves twice the rattlers in a dense sample' },
    { path: 'density_scale', label: 'generation density scale', unit: '-', value: 100, help: 'mass scaling: larger steps, keep I small' },
];
const under = (prefix, fields) => fields.map((f) => ({ ...f, path: prefix + f.path }));

const LIQUEFACTION = {
    label: 'liquefaction curve',
    quick: 'quick run: 1000 spheres, 3 amplitudes, 1 seed',
    fields: [
        NAME,
        { path: 'sample.generate.spheres', label: 'spheres', unit: '', value: 1000 },
        { path: 'sample.generate.target_porosity', label: 'target porosity n_t', unit: '-', value: 0.4445, help: 'generation step 1 (section 4.1): lower is denser; 0.4445 gives Table 1\'s loose n0 = 0.444 at 10 000 spheres, generated at I = 3e-4' },
        { path: 'sample.generate.adhesion_kPa', label: 'adhesion σ_A (steps 1-2)', unit: 'kPa', value: 3000, help: 'a temporary adhesion that holds a loose structure while it forms' },
        { path: 'sample.generate.p0_kPa', label: 'confining p0', unit: 'kPa', value: 300 },
        ...under('sample.generate.numerics.', GENERATION_NUMERICS),
        { path: 'seeds', label: 'seeds (a sample each)', unit: 'list', value: '1', list: true },
        { path: 'amplitudes', label: 'amplitudes CSR = q_cyc/(2 p0)', unit: 'list', value: '0.2, 0.25, 0.3', list: true, help: 'one cyclic undrained test per amplitude on each sample' },
        { path: 'max_cycles', label: 'max cycles', unit: '', value: 100 },
        { path: 'test.numerics.inertial_number', label: 'test inertial number', unit: '-', value: 0.005 },
        { path: 'test.numerics.density_scale', label: 'test density scale', unit: '-', value: 100 },
    ],
    // The paper's liquefaction curve (section 6.3, Fig. 15): the loose Hostun RF sample of
    // Table 1 at p0 = 300 kPa (n_t from sample_target, docs/protocol.md), amplitudes from a few
    // cycles to some tens of cycles to liquefaction.
    preset: {
        label: "the paper's preset (Fig. 15)",
        values: {
            'sample.generate.target_porosity': 0.4445, 'sample.generate.adhesion_kPa': 3000, 'sample.generate.p0_kPa': 300,
            'sample.generate.numerics.inertial_number': 3e-4, 'sample.generate.numerics.density_scale': 100,
            'amplitudes': '0.15, 0.2, 0.25, 0.3', 'seeds': '1, 2', 'max_cycles': 100, 'name': 'Fig. 15: loose Hostun RF',
            // the tests at the default rate, as docs/campaigns/liquefaction_n0_10000.json: N_liq
            // 0.76 of a rate-converged run's there (docs/accuracy.md), 0.4 at I = 0.01
            'test.numerics.inertial_number': 0.003, 'test.numerics.density_scale': 1,
        },
    },
};

const SWEEP = {
    label: 'sweep',
    fields: [NAME],
    areas: [
        { path: 'base', label: 'base job spec (JSON)', value: { kind: 'drained', sample: { job: 1 }, axial_strain_max: 0.02 } },
    ],
    // a table of overrides (sweep_form.js)
    rows: [{ 'contact.mu_max': 0.5 }, { 'contact.mu_max': 0.8 }],
};

// Section 4.1: the generation's n_t (and sigma_A) that reach a wanted n0 (and z0 or zm0).
const SAMPLE_TARGET = {
    label: 'sample target (n0, z0)',
    quick: 'quick run: 300 spheres, n0 = 0.40',
    fields: [
        NAME,
        { path: 'generate.spheres', label: 'spheres', unit: '', value: 300 },
        { path: 'generate.p0_kPa', label: 'confining p0', unit: 'kPa', value: 300 },
        { path: 'generate.target_porosity', label: 'start n_t', unit: '-', value: 0.42, help: 'the first guess of the generation\'s target porosity (step 1)' },
        { path: 'generate.adhesion_kPa', label: 'start σ_A (steps 1-2)', unit: 'kPa', value: 0, help: 'the adhesion of steps 1-2; searched too when z0 or zm0 is targeted' },
        ...under('generate.numerics.', GENERATION_NUMERICS),
        { path: 'target.n0', label: 'target n0', unit: '-', value: 0.40, help: 'the porosity after step 3, at p0' },
        { path: 'target.n0_tolerance', label: 'n0 tolerance ±', unit: '-', value: 0.005 },
        { path: 'target.z0', label: 'target z0 (optional)', unit: '-', value: '', help: 'coordination number after step 3; give it (or zm0) to search σ_A as well' },
        { path: 'target.zm0', label: 'or target zm0 (optional)', unit: '-', value: '', help: "Thornton's mechanical coordination number (spheres with fewer than two contacts left out)" },
        { path: 'target.z_tolerance', label: 'z tolerance ±', unit: '-', value: '' },
        { path: 'draws', label: 'draws (seeds per probe)', unit: '', value: 1, help: 'each probe is generated over this many seeds; the mean is what must reach the target' },
        { path: 'max_rounds', label: 'max rounds', unit: '', value: 6 },
    ],
    // docs/campaigns/sample_target_dense_1000.json (docs/calibration.md): Table 1's dense state.
    preset: {
        label: 'dense Hostun RF (docs/calibration.md)',
        values: {
            'name': 'dense Hostun RF, Table 1 (n0 = 0.369 at 350 kPa), 1000 spheres',
            'generate.spheres': 1000, 'generate.p0_kPa': 350, 'generate.target_porosity': 0.40, 'generate.adhesion_kPa': 300,
            'generate.numerics.inertial_number': 0.01, 'generate.numerics.density_scale': 100,
            'target.n0': 0.369, 'target.n0_tolerance': 0.003, 'target.z0': '', 'target.zm0': '', 'target.z_tolerance': '',
            'draws': 3, 'max_rounds': 6,
        },
    },
};

// Section 4.2: mu_min, mu_max, eta_r and each state's sigma_A fitted to stored references. The
// quick run is the service tests' reduced calibration (300 spheres, eta_r alone, budget 6) on the
// newest stored reference, a dense sample at 300 kPa: a drained test to 2 % of the same sphere
// count (the e2e test's own) has the points its objective reads.
const CALIBRATION = {
    label: 'calibration',
    quick: 'quick run: 300 spheres, eta_r alone, 6 evaluations',
    fields: [
        NAME,
        { path: 'budget', label: 'budget (evaluations)', unit: '', value: 6 },
        { path: 'batch', label: 'batch (optimisers in parallel)', unit: '', value: 2 },
        { path: 'draws', label: 'draws (seeds per reference)', unit: '', value: 1 },
        { path: 'order', label: 'order', unit: '', value: '', placeholder: 'staged', help: 'staged: the paper\'s steps (eta_r, then mu_min and mu_max, then σ_A); joint: all at once on q and εv' },
        { path: 'method', label: 'method (NLopt)', unit: '', value: '', placeholder: 'sbplx', help: 'sbplx, bobyqa, cobyla or neldermead' },
    ],
    // each evaluation's drained test, on every reference's state and p0
    test: [
        { path: 'test.axial_strain_max', label: 'test: axial strain ε1 max', unit: '%', value: 2, percent: true, help: 'where each evaluation\'s drained test stops. It must reach the end of every reference: the residual term (q_end) reads the last 30 % of a reference\'s strain, and the service refuses a test that stops short' },
        { path: 'test.numerics.inertial_number', label: 'test: inertial number I', unit: '-', value: 0.005, help: 'the loading rate; quasi-static below 1e-3. The quick run\'s 0.005 is fast and matches a reference made at that rate' },
        { path: 'test.numerics.records', label: 'test: records', unit: 'rows', value: 60, help: 'rows of each test\'s series; the objective is read on a 60-point grid of the reference\'s strain' },
    ],
    calibration: {
        states: { dense: { spheres: 300, target_porosity: 0.38, numerics: { inertial_number: 0.01, density_scale: 100 } } },
        // applied to the newest stored references with eps1, q_kPa and eps_v, one each
        references: [{ state: 'dense', p0_kPa: 300 }],
        parameters: { eta_r: { min: 0.05, max: 1, start: 0.8 } },
    },
    // docs/calibration.md's spec, on the two oldest stored references with eps1, q_kPa and
    // eps_v (a dense one at 200 kPa, a loose one at 300 kPa).
    preset: {
        label: "docs/calibration.md's spec",
        values: {
            'name': '', 'budget': 40, 'batch': 4, 'draws': 1, 'order': '', 'method': '',
            'test.axial_strain_max': 20, 'test.numerics.inertial_number': '', 'test.numerics.records': '',
        },
        calibration: {
            states: { dense: { spheres: 1000, target_porosity: 0.37, adhesion_kPa: 300 }, loose: { spheres: 1000, target_porosity: 0.46, adhesion_kPa: 3000 } },
            references: [{ state: 'dense', p0_kPa: 200 }, { state: 'loose', p0_kPa: 300 }],
            referencesFrom: 'oldest',
            parameters: { mu_min: { min: 0.05, max: 1, start: 0.2 }, eta_r: { start: 0.5 } },
        },
    },
};

export const CAMPAIGN_KINDS = {
    liquefaction_curve: LIQUEFACTION, sweep: SWEEP, sample_target: SAMPLE_TARGET, calibration: CALIBRATION,
};

/// The kinds whose next jobs depend on the last ones' (a batch at a time): a dry run counts
/// only the first batch.
export const ADAPTIVE_KINDS = ['sample_target', 'calibration'];

/// An area's text: JSON, on one line when short (a list of overrides), else indented.
export function areaText(area, value = area.value) {
    return typeof value === 'string' ? value : JSON.stringify(value, null, area.compact ? undefined : 1);
}

/// A kind's presets, the quick run (its first values) first.
export function presetsOf(def) {
    return [{ label: def.quick || 'first values', values: {}, calibration: def.calibration }, ...(def.preset ? [def.preset] : [])];
}
