#pragma once
// The plain-text packing format shared with other codes (YADE, LAMMPS converters in bench/):
//   lines starting with '#' are comments;
//   first data line: the 9 entries of H in row-major order (H's columns are the cell vectors), m;
//   then one sphere per line: x y z r, m.
#include "engine/cell.hpp"

#include <string>
#include <string_view>
#include <vector>

namespace vsl {

struct Packing {
    Mat3 h = Mat3::Identity();
    std::vector<Vec3> positions;
    std::vector<double> radii;
};

/// Round-trips doubles exactly (17 significant digits).
std::string format_packing(const Packing& p, std::string_view comment = {});
/// Throws std::invalid_argument with the line number on malformed input.
Packing parse_packing(std::string_view text);

} // namespace vsl
