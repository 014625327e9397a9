#pragma once
// A named table of results (one row per record), kept column-major as the store keeps it.
#include <string>
#include <vector>

namespace vsl::jobs {

struct Series {
    std::string name;
    std::vector<std::string> columns;
    std::vector<std::vector<double>> data; ///< data[column][row]

    Series() = default;
    Series(std::string n, std::vector<std::string> cols)
        : name(std::move(n)), columns(std::move(cols)), data(columns.size()) {}

    void add(const std::vector<double>& row) {
        for (std::size_t c = 0; c < columns.size(); ++c) data[c].push_back(row[c]);
    }
    std::size_t rows() const { return data.empty() ? 0 : data[0].size(); }
    /// Column by name; throws std::out_of_range when absent.
    const std::vector<double>& column(const std::string& col) const;
};

} // namespace vsl::jobs
