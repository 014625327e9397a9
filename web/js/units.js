// Units at the edge of the page: the service stores strains as fractions (jobs/state_point.cpp,
// and references are converted to them on upload), papers plot ε1 and εv in %. Every strain a
// person reads or types on this page is in %; the API sees fractions.

/// Columns that hold a strain (as the service names them): the normal strains and the
/// engineering shear strains gamma_ij of a program.
export function isStrain(col) {
    return /^(eps|gamma)/.test(col);
}

/// The factor from the stored value to the one shown: 100 for strains, else 1.
export function displayFactor(col) {
    return isStrain(col) ? 100 : 1;
}

// The service's column names as a person reads them, with the unit shown (strains in %).
const NAMES = {
    eps1: ['ε1', '%'], eps_v: ['εv', '%'], q_kPa: ['q', 'kPa'], p_kPa: ["p'", 'kPa'], e: ['e', '-'],
    du_kPa: ['Δu', 'kPa'], du_max_kPa: ['Δu max', 'kPa'], p_min_kPa: ["p' min", 'kPa'], cycle: ['cycle', ''],
    // a simple shear's: x1 is vertical (docs/programs.md), so s1 is sigma_v' and s12 is tau
    gamma12: ['γ12', '%'], gamma13: ['γ13', '%'], gamma23: ['γ23', '%'],
    s12_kPa: ['τ12', 'kPa'], s13_kPa: ['τ13', 'kPa'], s23_kPa: ['τ23', 'kPa'],
};

/// "p_kPa" -> "p' (kPa)"; a column it does not know stays as the service names it.
export function columnName(col, withUnit = true) {
    const n = NAMES[col];
    if (!n) return col;
    return withUnit && n[1] && n[1] !== '-' ? `${n[0]} (${n[1]})` : n[0];
}

/// The unit a column is shown in ('' if none or unknown).
export function columnUnit(col) {
    const u = NAMES[col]?.[1];
    return u && u !== '-' ? u : '';
}
