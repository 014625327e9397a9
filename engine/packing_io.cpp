#include "engine/packing_io.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace vsl {

std::string format_packing(const Packing& p, std::string_view comment) {
    std::string out = "# vsl packing v1: H row-major (columns = cell vectors), then x y z r; SI\n";
    if (!comment.empty()) out += "# " + std::string(comment) + "\n";
    char buf[512];
    const Mat3& h = p.h;
    std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
                  h(0, 0), h(0, 1), h(0, 2), h(1, 0), h(1, 1), h(1, 2), h(2, 0), h(2, 1), h(2, 2));
    out += buf;
    for (std::size_t k = 0; k < p.radii.size(); ++k) {
        const Vec3& x = p.positions[k];
        std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g %.17g\n", x[0], x[1], x[2], p.radii[k]);
        out += buf;
    }
    return out;
}

namespace {

std::vector<double> parse_numbers(std::string_view line, std::size_t line_no) {
    std::vector<double> v;
    std::size_t pos = 0;
    while (pos < line.size()) {
        while (pos < line.size() && (line[pos] == ' ' || line[pos] == '\t' || line[pos] == '\r'))
            ++pos;
        if (pos >= line.size()) break;
        double x;
        const auto res = std::from_chars(line.data() + pos, line.data() + line.size(), x);
        if (res.ec != std::errc() || !std::isfinite(x))
            throw std::invalid_argument("packing line " + std::to_string(line_no) +
                                        ": not a finite number");
        v.push_back(x);
        pos = static_cast<std::size_t>(res.ptr - line.data());
    }
    return v;
}

} // namespace

Packing parse_packing(std::string_view text) {
    Packing p;
    bool have_cell = false;
    std::size_t line_no = 0, pos = 0;
    while (pos <= text.size()) {
        const std::size_t end = std::min(text.find('\n', pos), text.size());
        const std::string_view line = text.substr(pos, end - pos);
        pos = end + 1;
        ++line_no;
        const auto first = line.find_first_not_of(" \t\r");
        if (first == std::string_view::npos || line[first] == '#') {
            if (end == text.size()) break;
            continue;
        }
        const auto v = parse_numbers(line, line_no);
        if (!have_cell) {
            if (v.size() != 9)
                throw std::invalid_argument("packing line " + std::to_string(line_no) +
                                            ": the cell line needs 9 numbers (H row-major)");
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c) p.h(r, c) = v[3 * r + c];
            if (!(p.h.determinant() > 0))
                throw std::invalid_argument("packing line " + std::to_string(line_no) +
                                            ": the cell matrix must have det(H) > 0");
            have_cell = true;
        } else {
            if (v.size() != 4)
                throw std::invalid_argument("packing line " + std::to_string(line_no) +
                                            ": a sphere line needs 4 numbers (x y z r)");
            if (!(v[3] > 0))
                throw std::invalid_argument("packing line " + std::to_string(line_no) +
                                            ": radius must be > 0");
            p.positions.emplace_back(v[0], v[1], v[2]);
            p.radii.push_back(v[3]);
        }
        if (end == text.size()) break;
    }
    if (!have_cell) throw std::invalid_argument("packing: no cell line");
    if (p.radii.empty()) throw std::invalid_argument("packing: no spheres");
    return p;
}

} // namespace vsl
