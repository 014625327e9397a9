// The fields of every job kind, as the form shows them: a mirror of jobs/spec.cpp (names, units,
// and in `value` the spec's default, or for a required field an example). The form only collects values; the service validates them, and its messages are
// what the page shows, so the two cannot disagree on what is allowed.

/// Table 1 of Sibille, Benahmed & Darve (2021): the contact law's calibration (Hostun RF sand),
/// the defaults of ContactParams.
export const TABLE1_CONTACT = [
    { key: 'Ec_MPa', label: 'E_c', unit: 'MPa', value: 500 },
    { key: 'alpha_t', label: 'α_t = k_t/k_n', unit: '-', value: 0.3 },
    { key: 'alpha_r', label: 'α_r', unit: '-', value: 5 },
    { key: 'mu_min', label: 'μ_min', unit: '-', value: 0.35 },
    { key: 'mu_max', label: 'μ_max', unit: '-', value: 1.22 },
    { key: 'sigma_c_ref_kPa', label: 'σ_c^R', unit: 'kPa', value: 167 },
    { key: 'eta_r', label: 'η_r', unit: '-', value: 0.25 },
];

/// Sample generation (section 4.1), the body of {"kind": "generate"} or of sample.generate.
export const GENERATION_FIELDS = [
    { key: 'spheres', label: 'spheres', unit: '', value: 1000, integer: true },
    { key: 'seed', label: 'seed', unit: '', value: 1, integer: true },
    { key: 'target_porosity', label: 'target porosity n_t', unit: '-', value: 0.37 },
    { key: 'adhesion_kPa', label: 'adhesion σ_A (steps 1-2)', unit: 'kPa', value: 0 },
    { key: 'p0_kPa', label: 'confining p0', unit: 'kPa', value: 300 },
    { key: 'cloud_porosity', label: 'cloud porosity', unit: '-', value: 0.7 },
];

/// Loading rate and integrator settings (Numerics), shared by every kind.
export const NUMERICS_FIELDS = [
    { key: 'inertial_number', label: 'inertial number I', unit: '-', value: 0.003 },
    { key: 'density_scale', label: 'density scale', unit: '-', value: 1 },
    { key: 'damping', label: 'damping', unit: '-', value: 0.2 },
    { key: 'records', label: 'records', unit: 'rows', value: 400, integer: true },
    { key: 'threads', label: 'threads', unit: '', value: 1, integer: true },
];

/// The fields of each test kind beside "sample" (stresses kPa).
export const TEST_FIELDS = {
    drained: [
        { key: 'axial_strain_max', label: 'axial strain ε1 max', unit: '-', value: 0.2 },
    ],
    undrained: [
        { key: 'axial_strain_max', label: 'axial strain ε1 max', unit: '-', value: 0.2 },
    ],
    q_constant: [
        { key: 'q_kPa', label: 'deviator q (held)', unit: 'kPa', value: 119, required: true },
        { key: 'axial_strain_max', label: 'axial strain ε1 max', unit: '-', value: 0.2 },
        { key: 'stress_rate_kPa_s', label: 'stress rate c (< 0; 0: derived)', unit: 'kPa/s', value: 0 },
        { key: 'collapse_strain_rate_factor', label: 'collapse at ε1 rate ×', unit: '-', value: 20 },
        { key: 'collapse_strain', label: 'collapse strain past peak', unit: '-', value: 0.01 },
    ],
    cyclic_undrained: [
        { key: 'q_cyc_kPa', label: 'cyclic amplitude q_cyc', unit: 'kPa', value: 60, required: true },
        { key: 'max_cycles', label: 'max cycles', unit: '', value: 100, integer: true },
        { key: 'liquefaction_p_ratio', label: "liquefied at p'/p0 <", unit: '-', value: 0.05 },
        { key: 'liquefaction_double_amplitude', label: 'or DA strain ≥ (0: off)', unit: '-', value: 0 },
        { key: 'instability_strain', label: 'instability at |ε1| >', unit: '-', value: 0.005 },
        { key: 'q_rate_kPa_s', label: 'q rate (0: derived)', unit: 'kPa/s', value: 0 },
    ],
    proportional: [
        { key: 'b', label: 'b', unit: '-', value: 0 },
        { key: 'strain_turning_points', label: 'ε1 turning points', unit: 'list', value: '0.06, 0.022, 0.06, 0.022, 0.06', list: true },
    ],
    circular: [
        { key: 'I2_kPa', label: 'I2 (radius)', unit: 'kPa', value: 420, required: true },
        { key: 'lode_start_deg', label: 'Lode angle start', unit: '°', value: -120 },
        { key: 'lode_end_deg', label: 'Lode angle end', unit: '°', value: 600 },
        { key: 'lode_rate_deg_s', label: 'Lode rate (0: derived)', unit: '°/s', value: 0 },
    ],
};

export const TEST_KINDS = Object.keys(TEST_FIELDS);

/// The two setups of Table 1 (docs/replicate.py): what differs between the dense and the loose
/// sample is the target porosity of step 1, the adhesion of steps 1-2 and p0.
export const PRESETS = {
    'Hostun RF dense': { target_porosity: 0.37, adhesion_kPa: 300, p0_kPa: 350 },
    'Hostun RF loose': { target_porosity: 0.46, adhesion_kPa: 3000, p0_kPa: 300 },
};
