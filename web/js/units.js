// Units at the edge of the page: the service stores strains as fractions (jobs/state_point.cpp,
// and references are converted to them on upload), papers plot ε1 and εv in %. Every strain a
// person reads or types on this page is in %; the API sees fractions.

/// Columns that hold a strain (as the service names them).
export function isStrain(col) {
    return /^eps/.test(col);
}

/// The factor from the stored value to the one shown: 100 for strains, else 1.
export function displayFactor(col) {
    return isStrain(col) ? 100 : 1;
}
