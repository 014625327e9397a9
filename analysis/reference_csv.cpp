#include "analysis/reference_csv.hpp"

#include "common/utf8.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <set>

namespace vsl::analysis {

namespace {

using jobs::Problem;

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
        s.remove_suffix(1);
    return s;
}

/// Splits one line into fields; a field may be "quoted" with "" for a quote inside. False when
/// a quote is not closed.
bool split_fields(std::string_view line, char sep, std::vector<std::string>& out) {
    out.clear();
    std::size_t i = 0;
    while (true) {
        std::string field;
        // leading blanks before a possible quote
        std::size_t j = i;
        while (j < line.size() && (line[j] == ' ' || line[j] == '\t') && line[j] != sep) ++j;
        if (j < line.size() && line[j] == '"') {
            i = j + 1;
            bool closed = false;
            while (i < line.size()) {
                if (line[i] == '"') {
                    if (i + 1 < line.size() && line[i + 1] == '"') {
                        field += '"';
                        i += 2;
                        continue;
                    }
                    closed = true;
                    ++i;
                    break;
                }
                field += line[i++];
            }
            if (!closed) return false;
            // only blanks may follow the closing quote
            while (i < line.size() && line[i] != sep) {
                if (line[i] != ' ' && line[i] != '\t' && line[i] != '\r') return false;
                ++i;
            }
            out.push_back(std::move(field));
        } else {
            std::size_t end = line.find(sep, i);
            if (end == std::string_view::npos) end = line.size();
            out.emplace_back(trim(line.substr(i, end - i)));
            i = end;
        }
        if (i >= line.size()) return true;
        ++i; // the separator
    }
}

bool parse_number(std::string_view s, double& v) {
    s = trim(s);
    if (s.empty()) {
        v = std::numeric_limits<double>::quiet_NaN();
        return true;
    }
    if (s.front() == '+') s.remove_prefix(1);
    if (s.empty() || s.front() == '+' || s.front() == ' ') return false;
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    return ec == std::errc() && p == s.data() + s.size();
}

class ProblemList {
  public:
    explicit ProblemList(std::vector<Problem>& p) : p_(p) {}
    void add(std::string field, std::string message) {
        if (count_++ < max_csv_problems) {
            p_.push_back({std::move(field), std::move(message)});
        } else if (count_ == max_csv_problems + 1) {
            p_.push_back({"", "more problems not listed"});
        }
    }
    bool any() const { return count_ > 0; }

  private:
    std::vector<Problem>& p_;
    std::size_t count_ = 0;
};

/// UTF-8 text without control characters.
bool printable(std::string_view s) {
    for (unsigned char c : s)
        if (c < 0x20 || c == 0x7f) return false;
    return valid_utf8(s);
}

} // namespace

ReferenceCsv parse_reference_csv(std::string_view text, std::vector<Problem>& problems) {
    ReferenceCsv out;
    ProblemList pl(problems);
    if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3); // UTF-8 byte order mark

    bool have_header = false;
    char sep = ',';
    std::vector<std::string> fields;
    std::size_t line_no = 0;
    std::size_t pos = 0;
    while (pos < text.size()) {
        std::size_t end = text.find('\n', pos);
        if (end == std::string_view::npos) end = text.size();
        std::string_view line = text.substr(pos, end - pos);
        pos = end + 1;
        ++line_no;
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        const std::string_view t = trim(line);
        if (t.empty() || t.front() == '#') continue;
        const std::string where = "line " + std::to_string(line_no);

        if (!have_header) {
            have_header = true;
            if (line.find(',') == std::string_view::npos) {
                if (line.find(';') != std::string_view::npos)
                    sep = ';';
                else if (line.find('\t') != std::string_view::npos)
                    sep = '\t';
            }
            if (!split_fields(line, sep, fields)) {
                pl.add("header", where + ": a quote is not closed");
                break;
            }
            if (fields.size() > max_csv_columns) {
                pl.add("header", std::to_string(fields.size()) + " columns; at most " +
                                     std::to_string(max_csv_columns));
                break;
            }
            std::set<std::string> seen;
            for (std::size_t c = 0; c < fields.size(); ++c) {
                std::string_view f = trim(fields[c]);
                std::string unit;
                const std::size_t open = f.find('[');
                if (open != std::string_view::npos) {
                    const std::size_t close = f.find(']', open);
                    if (close == std::string_view::npos || !trim(f.substr(close + 1)).empty()) {
                        pl.add("header", "column " + std::to_string(c + 1) +
                                             ": write the unit as 'name [unit]'");
                    } else {
                        unit = std::string(trim(f.substr(open + 1, close - open - 1)));
                    }
                    f = trim(f.substr(0, open));
                }
                std::string name(f);
                if (name.size() > max_csv_name_bytes || unit.size() > max_csv_name_bytes) {
                    pl.add("header", "column " + std::to_string(c + 1) + ": a name or unit over " +
                                         std::to_string(max_csv_name_bytes) + " bytes");
                } else if (name.empty()) {
                    pl.add("header", "column " + std::to_string(c + 1) + " has no name");
                } else if (!printable(name) || !printable(unit)) {
                    pl.add("header", "column " + std::to_string(c + 1) +
                                         ": control characters or bytes that are not UTF-8 "
                                         "in the name or unit");
                } else if (!seen.insert(name).second) {
                    pl.add("header", "column name '" + name + "' appears twice");
                }
                out.columns.push_back(std::move(name));
                out.units.push_back(std::move(unit));
            }
            out.data.assign(out.columns.size(), {});
            continue;
        }

        if (!split_fields(line, sep, fields)) {
            pl.add(where, "a quote is not closed");
            continue;
        }
        if (!out.data.empty() && out.data[0].size() >= max_csv_rows) {
            pl.add(where, "more than " + std::to_string(max_csv_rows) + " data rows");
            break;
        }
        if (fields.size() != out.columns.size()) {
            pl.add(where, std::to_string(fields.size()) + " fields, the header has " +
                              std::to_string(out.columns.size()));
            continue;
        }
        for (std::size_t c = 0; c < fields.size(); ++c) {
            double v = 0;
            if (!parse_number(fields[c], v)) {
                std::string shown = fields[c].substr(0, 40);
                if (!printable(shown)) shown = "(binary)";
                pl.add(where + ", column " + out.columns[c], "'" + shown + "' is not a number");
                v = std::numeric_limits<double>::quiet_NaN();
            }
            out.data[c].push_back(v);
        }
    }
    if (!have_header) {
        pl.add("header", "no header line: the first line names the columns, e.g. "
                         "'eps1 [-],q_kPa [kPa]'");
    } else if (!pl.any() && (out.data.empty() || out.data[0].empty())) {
        pl.add("data", "no data rows below the header");
    }
    return out;
}

std::string format_csv(const std::vector<std::string>& columns, const db::Columns& data,
                       const std::vector<std::string>& units) {
    std::string out;
    for (std::size_t c = 0; c < columns.size(); ++c) {
        if (c) out += ',';
        out += columns[c];
        if (c < units.size() && !units[c].empty()) out += " [" + units[c] + "]";
    }
    out += '\n';
    const std::size_t rows = data.empty() ? 0 : data[0].size();
    out.reserve(out.size() + rows * columns.size() * 12);
    char buf[64];
    for (std::size_t r = 0; r < rows; ++r) {
        for (std::size_t c = 0; c < data.size(); ++c) {
            if (c) out += ',';
            const double v = data[c][r];
            if (std::isnan(v)) {
                out += "nan";
                continue;
            }
            const auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
            out.append(buf, p);
        }
        out += '\n';
    }
    return out;
}

} // namespace vsl::analysis
