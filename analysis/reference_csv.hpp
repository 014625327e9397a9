#pragma once
// Reference (laboratory) curves uploaded as CSV. The header names the columns and gives each
// unit in brackets, e.g.
//     # drained triaxial, Hostun sand, p0 = 300 kPa
//     eps1 [-],q_kPa [kPa]
//     0,0
//     0.001,41.5
// Lines starting with '#' and blank lines are skipped; the separator is ',' (';' or a tab when
// the header has no comma); fields may be double-quoted; an empty field or "nan" is a missing
// value (NaN). Every problem is reported at once (the first max_csv_problems of them).
#include "db/records.hpp"
#include "jobs/spec_reader.hpp"

#include <string>
#include <string_view>
#include <vector>

namespace vsl::analysis {

inline constexpr std::size_t max_csv_problems = 20;
/// A laboratory curve has a handful of columns and at most some thousand rows; the limits keep
/// one upload (and every list that shows its columns) small.
inline constexpr std::size_t max_csv_columns = 64;
inline constexpr std::size_t max_csv_rows = 1'000'000;
inline constexpr std::size_t max_csv_name_bytes = 100; ///< a column's name or unit

struct ReferenceCsv {
    std::vector<std::string> columns; ///< names, distinct, non-empty
    std::vector<std::string> units;   ///< one per column ("" when the header gives none)
    db::Columns data;                 ///< data[column][row]
};

/// Parses `text`; on any problem, `problems` says where ("header", "line 7", "line 7, column
/// q_kPa") and what, and the result is to be ignored.
ReferenceCsv parse_reference_csv(std::string_view text, std::vector<jobs::Problem>& problems);

/// Writes columns as CSV with the same header convention (units in brackets when given);
/// numbers round-trip exactly (shortest form), NaN as "nan".
std::string format_csv(const std::vector<std::string>& columns, const db::Columns& data,
                       const std::vector<std::string>& units = {});

} // namespace vsl::analysis
