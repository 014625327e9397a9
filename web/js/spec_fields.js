// The fields of every job kind, as the form shows them: a mirror of jobs/spec.cpp (names, units,
// and in `value` the spec's default, or for a required field an example). The form only collects
// values; the service validates them, and its messages are what the page shows, so the two
// cannot disagree on what is allowed. Strains (`percent`) are typed and shown in %, as papers
// give them, and sent as fractions. `help` explains the jargon beside the field.

/// Table 1 of Sibille, Benahmed & Darve (2021): the contact law's calibration (Hostun RF sand),
/// the defaults of ContactParams.
export const TABLE1_CONTACT = [
    { key: 'Ec_MPa', label: 'E_c', unit: 'MPa', value: 500 },
    { key: 'alpha_t', label: 'α_t = k_t/k_n', unit: '-', value: 0.3, help: 'tangential over normal contact stiffness' },
    { key: 'alpha_r', label: 'α_r', unit: '-', value: 5, help: 'rolling stiffness coefficient (Eq. 7): resistance of a contact to rolling' },
    { key: 'mu_min', label: 'μ_min', unit: '-', value: 0.35, help: 'friction coefficient at high contact stress (it falls from μ_max to μ_min with the stress, Eq. 4)' },
    { key: 'mu_max', label: 'μ_max', unit: '-', value: 1.22 },
    { key: 'sigma_c_ref_kPa', label: 'σ_c^R', unit: 'kPa', value: 167, help: 'reference contact stress of the friction law (Eq. 4)' },
    { key: 'eta_r', label: 'η_r', unit: '-', value: 0.25, help: 'rolling friction: the largest rolling moment over normal force times radius (Eq. 8)' },
];

/// Sample generation (section 4.1), the body of {"kind": "generate"} or of sample.generate.
export const GENERATION_FIELDS = [
    // required on the page (the spec's default is 1000): the size sets a run's cost, and a
    // submission of the form as it loads must be refused, not a long run queued
    { key: 'spheres', label: 'spheres', unit: '', value: 1000, integer: true, required: true },
    { key: 'seed', label: 'seed', unit: '', value: 1, integer: true },
    { key: 'target_porosity', label: 'target porosity n_t', unit: '-', value: 0.37, help: 'step 1 of the generation (section 4.1) compresses the cloud until its porosity is n_t: lower is denser' },
    { key: 'adhesion_kPa', label: 'adhesion σ_A (steps 1-2)', unit: 'kPa', value: 0, help: 'a temporary contact adhesion that holds a loose structure while it forms (steps 1-2), then is taken to 0' },
    { key: 'p0_kPa', label: 'confining p0', unit: 'kPa', value: 300 },
    { key: 'cloud_porosity', label: 'cloud porosity', unit: '-', value: 0.7, help: 'porosity of the random cloud of spheres that step 1 starts from (no contacts yet)' },
];

/// Loading rate and integrator settings (Numerics), shared by every kind.
export const NUMERICS_FIELDS = [
    { key: 'inertial_number', label: 'inertial number I', unit: '-', value: 0.003, help: 'loading rate without dimension, strain rate × d × √(ρ/p): below 1e-3 the test is quasi-static; larger runs faster and less accurately' },
    { key: 'density_scale', label: 'density scale', unit: '-', value: 1, help: 'the grains\' density is multiplied by this to allow a larger time step (mass scaling); keep I small when it is large' },
    { key: 'rotational_inertia_scale', label: 'spin inertia scale', unit: '-', value: 0, help: 'multiplies the grains\' moments of inertia alone; empty or 0: in a drained test, derived so that the spins are no stiffer than the translations (about 2.5x fewer steps, docs/time_step.md), 1 in generation and in undrained, q-constant and cyclic tests; 1: the spheres\' own inertia' },
    { key: 'damping', label: 'damping', unit: '-', value: 0.2, help: 'local (Cundall) numerical damping of the grains\' accelerations' },
    { key: 'records', label: 'records', unit: 'rows', value: 400, integer: true, help: 'rows of the test\'s series: points of its curves, spread over the whole test (1000 over 20 % of strain: 50 in each 1 %)' },
    { key: 'threads', label: 'threads', unit: '', value: 1, integer: true },
];

/// The fields of each test kind beside "sample" (stresses kPa).
export const TEST_FIELDS = {
    // ε1 max is required on the page, as the spheres are (the spec's default is 20 %)
    drained: [
        { key: 'axial_strain_max', label: 'axial strain ε1 max', unit: '%', value: 20, percent: true, required: true },
    ],
    undrained: [
        { key: 'axial_strain_max', label: 'axial strain ε1 max', unit: '%', value: 20, percent: true, required: true },
    ],
    q_constant: [
        { key: 'q_kPa', label: 'deviator q (held)', unit: 'kPa', value: 119, required: true },
        { key: 'axial_strain_max', label: 'axial strain ε1 max', unit: '%', value: 20, percent: true },
        { key: 'stress_rate_kPa_s', label: 'stress rate c (< 0; 0: derived)', unit: 'kPa/s', value: 0 },
        { key: 'collapse_strain_rate_factor', label: 'collapse at ε1 rate ×', unit: '-', value: 20 },
        { key: 'collapse_strain', label: 'collapse strain past peak', unit: '%', value: 1, percent: true },
    ],
    cyclic_undrained: [
        { key: 'q_cyc_kPa', label: 'cyclic amplitude q_cyc', unit: 'kPa', value: 60, help: 'give q_cyc or the cyclic stress ratio, not both' },
        { key: 'cyclic_stress_ratio', label: 'or CSR = q_cyc / (2 p0)', unit: '-', value: '', help: 'the cyclic stress ratio of the liquefaction curve (Fig. 15); empty q_cyc to use it' },
        { key: 'max_cycles', label: 'max cycles', unit: '', value: 100, integer: true },
        { key: 'liquefaction_p_ratio', label: "liquefied at p'/p0 <", unit: '-', value: 0.05, help: 'the test ends as liquefied when the mean effective stress falls below this fraction of p0' },
        { key: 'liquefaction_double_amplitude', label: 'or DA strain ≥ (0: off)', unit: '%', value: 0, percent: true, help: 'double amplitude: peak-to-peak axial strain within a cycle' },
        { key: 'instability_strain', label: 'instability at |ε1| >', unit: '%', value: 0.5, percent: true },
        { key: 'softening_ratio', label: 'softening onset at half-cycle strain ×', unit: '-', value: 2, help: "the onset is marked where one half cycle strains the sample this many times as much as the first cycle did (its secant stiffness below 1/ratio of the first cycle's)" },
        { key: 'q_rate_kPa_s', label: 'q rate (0: derived)', unit: 'kPa/s', value: 0 },
    ],
    proportional: [
        { key: 'b', label: 'b', unit: '-', value: 0 },
        { key: 'strain_turning_points', label: 'ε1 turning points', unit: '%', value: '6, 2.2, 6, 2.2, 6', list: true, percent: true },
    ],
    circular: [
        { key: 'I2_kPa', label: 'I2 (radius)', unit: 'kPa', value: 420, required: true },
        { key: 'lode_start_deg', label: 'Lode angle start', unit: '°', value: -120 },
        { key: 'lode_end_deg', label: 'Lode angle end', unit: '°', value: 600 },
        { key: 'lode_rate_deg_s', label: 'Lode rate (0: derived)', unit: '°/s', value: 0 },
    ],
};

export const TEST_KINDS = Object.keys(TEST_FIELDS);

/// How many states of the sample a test stores along its loading for the 3D view (its start and
/// end besides); empty: the service's 5 (a campaign's tests: the end only). docs/snapshots.md.
export const SNAPSHOTS_FIELD = {
    key: 'snapshots', label: '3D snapshots (empty: 5)', unit: '', value: 5, integer: true,
    help: 'states of the sample stored along the loading for the Sample 3D tab and the VTK series, besides the one before loading and the end state (0: the end only); 0 to 50, at most about 280 bytes a sphere each',
};

/// The two setups of Table 1 (docs/replicate.py): what differs between the dense and the loose
/// sample is the target porosity of step 1, the adhesion of steps 1-2 and p0. The n_t are those
/// sample_target found for Table 1's n0 (0.369, 0.444) at 10 000 spheres, generated at I = 3e-4
/// (docs/replication.md); a sample_target campaign finds them anew for another size or rate.
/// A preset may also choose the kind and fill its test fields: Fig. 13's cyclic test as
/// docs/protocol.md reads it from the text (p0 = 200 kPa from the onset's p' + du = p0 + q/3,
/// q_cyc/(2 p0) = 0.115 from Fig. 15's experimental line at its experiment's N = 5).
const LOOSE = { target_porosity: 0.4445, adhesion_kPa: 3000, p0_kPa: 300 };
export const PRESETS = {
    'Hostun RF dense': { generation: { target_porosity: 0.3691, adhesion_kPa: 300, p0_kPa: 350 } },
    'Hostun RF loose': { generation: LOOSE },
    'Fig. 13 (cyclic, loose)': {
        generation: LOOSE,
        kind: 'cyclic_undrained',
        test: { p0_kPa: 200, q_cyc_kPa: '', cyclic_stress_ratio: 0.115, max_cycles: 200 },
    },
};
