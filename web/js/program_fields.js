// The `program` kind on the form (docs/programs.md): a preset, whose fields mirror
// jobs/paths/program_presets.cpp (names, the spec's defaults in `value`, for a required field an
// example; the ranges in the help are the service's), or stages typed as JSON. As for the other
// kinds, the service validates and the page shows its messages beside the fields.

/// The presets' fields, by preset name; each sits under "preset" in the spec.
export const PROGRAM_PRESETS = {
    k0: {
        label: 'K0 compression (oedometric)',
        fields: [
            { key: 's11_kPa', label: "vertical stress σ'v = s11 to reach", unit: 'kPa', value: 700, required: true, help: 'the vertical strain ε11 grows, the horizontal strains held at 0, until s11 reaches this; give more than the consolidation\'s p0, at most 1e6 kPa' },
            { key: 'rate', label: 'ε11 rate × reference', unit: '-', value: 1, help: 'the strain rate as a multiple of the test numerics\' reference rate (that of the inertial number I); 1e-3 to 1e3' },
            { key: 'phi_deg', label: "φ' for Jaky (optional)", unit: '°', value: '', help: "a friction angle (from a drained test of the same sample, 0 to 90°): the summary then sets Jaky's K0 = 1 − sin φ' beside the measured K0; empty: no Jaky" },
        ],
    },
    simple_shear: {
        label: 'drained simple shear',
        fields: [
            { key: 'gamma12', label: 'shear strain γ12 to reach', unit: '%', value: 10, percent: true, required: true, help: 'engineering shear strain 2ε12 at which the test ends; s11 is held at its value after the consolidation and the horizontal strains at 0; above 0, at most 100 %' },
            { key: 'rate', label: 'γ12 rate × reference', unit: '-', value: 1, help: 'the shear strain rate as a multiple of the test numerics\' reference rate (that of the inertial number I); 1e-3 to 1e3' },
        ],
    },
    cyclic_simple_shear: {
        label: 'cyclic simple shear (constant volume)',
        fields: [
            { key: 'csr', label: "CSR = τ_cyc / σ'v0", unit: '-', value: 0.1, required: true, help: "cyclic stress ratio: the shear stress cycles between −CSR·p0 and +CSR·p0 (σ'v0 = p0 after the isotropic consolidation, so p0 must be given); above 0, at most 2" },
            { key: 'max_cycles', label: 'max cycles', unit: 'cycles', value: 100, integer: true, help: 'the test ends after this many full cycles without liquefaction; 1 to 1e6' },
            { key: 'waveform', label: 'waveform', unit: '', value: 'triangle', choices: ['triangle', 'sine'], help: 'triangle: the shear stress ramps at a constant rate and turns at each bound; sine: it follows a sine of the same period' },
            { key: 'ru', label: 'liquefied at r_u ≥', unit: '-', value: 0.95, help: "excess pore pressure ratio on the vertical stress, r_u = 1 − σ'v / σ'v0, that counts as liquefaction; above 0, at most 1" },
            { key: 'gamma_single_amplitude', label: 'or single-amplitude γ12 ≥', unit: '%', value: 3.75, percent: true, help: 'the single-amplitude shear strain that counts as liquefaction (3.75 %, the usual criterion of practice); above 0, at most 100 %' },
        ],
    },
};

/// The choice of the form beside the presets: the stages written out.
export const CUSTOM_STAGES = 'custom';

/// Two stages of docs/programs.md's worked example, a K0 compression then a drained simple
/// shear; the K0 stop is above the dense preset's p0 (350 kPa), so that the stage has a path.
/// One stage a line, as docs/programs.md writes them.
const EXAMPLE = [
    {
        name: 'K0 compression',
        control: { 11: { rate: 1 }, 22: { rate: 0 }, 33: { rate: 0 } },
        stop: { s11_kPa_above: 700 },
    },
    {
        name: 'drained shear',
        control: { 11: { hold: true }, 22: { rate: 0 }, 33: { rate: 0 }, 12: { rate: 1 } },
        stop: { gamma12_above: 0.002 },
    },
];
export const EXAMPLE_STAGES = `[\n${EXAMPLE.map((st) => ' ' + JSON.stringify(st)).join(',\n')}\n]`;

export const STAGES_FIELD = {
    key: 'stages', label: 'stages (JSON)', unit: '',
    help: 'a list of stages, each {name, drainage, control, stop}: every component (11 … 12) gets a rate, a target_kPa, a ramp, hold or cycles, and the stage ends at the first stop condition that holds (docs/programs.md); strains here are fractions',
};
