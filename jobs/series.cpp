#include "jobs/series.hpp"

#include <stdexcept>

namespace vsl::jobs {

const std::vector<double>& Series::column(const std::string& col) const {
    for (std::size_t c = 0; c < columns.size(); ++c)
        if (columns[c] == col) return data[c];
    throw std::out_of_range("series " + name + " has no column " + col);
}

} // namespace vsl::jobs
