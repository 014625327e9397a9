#pragma once
// Units at the edge: a reference curve is stored in the units of the job series it is compared
// with (strains as fractions, stresses in kPa), whatever its header said. A lab file headed
// "eps1 [%]" was stored 100x off before; now it is converted on upload, and the upload says so.
#include "analysis/reference_csv.hpp"

#include <string>
#include <vector>

namespace vsl::analysis {

struct UnitConversion {
    std::string column;
    std::string from, to; ///< the header's unit and the stored one
    double factor = 1;    ///< stored = factor * given
};

/// Converts in place the columns whose name says what they hold: strains (names starting with
/// "eps") given in % or ‰ become fractions ("-"), stresses (names ending in "_kPa") given in Pa,
/// MPa or GPa become kPa. A unit that cannot be such a quantity (eps1 [mm], q_kPa [N]) is a
/// problem naming the column and the units allowed. Other columns are kept as they are.
std::vector<UnitConversion> to_series_units(ReferenceCsv& csv,
                                            std::vector<jobs::Problem>& problems);

} // namespace vsl::analysis
