#include "analysis/vtk.hpp"

#include <charconv>
#include <cstdint>

namespace vsl::analysis {

namespace {

/// Shortest round-trip text of a double, so that a reader gets back the very value written.
void put(std::string& out, double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, r.ptr);
    out += ' ';
}

void put(std::string& out, std::int64_t v) {
    out += std::to_string(v);
    out += ' ';
}

void open_array(std::string& out, const char* type, const char* name, int components) {
    out += "<DataArray type=\"";
    out += type;
    out += "\" Name=\"";
    out += name;
    out += "\" NumberOfComponents=\"" + std::to_string(components) + "\" format=\"ascii\">\n";
}

void close_array(std::string& out) {
    out += "\n</DataArray>\n";
}

std::string head() {
    return "<?xml version=\"1.0\"?>\n"
           "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
           "header_type=\"UInt64\">\n<UnstructuredGrid>\n";
}

std::string piece(std::size_t points, std::size_t cells) {
    return "<Piece NumberOfPoints=\"" + std::to_string(points) + "\" NumberOfCells=\"" +
           std::to_string(cells) + "\">\n";
}

/// Cells of `per_cell` consecutive points each, of VTK cell type `type` (1 vertex, 3 line).
void cells(std::string& out, std::size_t count, int per_cell, int type) {
    out += "<Cells>\n";
    open_array(out, "Int64", "connectivity", 1);
    for (std::size_t k = 0; k < count * per_cell; ++k) put(out, std::int64_t(k));
    close_array(out);
    open_array(out, "Int64", "offsets", 1);
    for (std::size_t k = 1; k <= count; ++k) put(out, std::int64_t(k * per_cell));
    close_array(out);
    open_array(out, "UInt8", "types", 1);
    for (std::size_t k = 0; k < count; ++k) put(out, std::int64_t(type));
    close_array(out);
    out += "</Cells>\n";
}

void points(std::string& out, const std::vector<Vec3>& xs) {
    out += "<Points>\n";
    open_array(out, "Float64", "Points", 3);
    for (const Vec3& x : xs)
        for (int a = 0; a < 3; ++a) put(out, x[a]);
    close_array(out);
    out += "</Points>\n";
}

/// The cell (edge vectors as columns, row-major) and the time, so that a reader can compute
/// the sample's stress from the contacts (sigma = sum f (x) branch / V).
void field_data(std::string& out, const jobs::SampleSnapshot& s) {
    out += "<FieldData>\n";
    out += "<DataArray type=\"Float64\" Name=\"cell_m\" NumberOfTuples=\"1\" "
           "NumberOfComponents=\"9\" format=\"ascii\">\n";
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) put(out, s.h(a, b));
    close_array(out);
    out += "<DataArray type=\"Float64\" Name=\"time_s\" NumberOfTuples=\"1\" "
           "NumberOfComponents=\"1\" format=\"ascii\">\n";
    put(out, s.time);
    close_array(out);
    out += "</FieldData>\n";
}

/// A point-data vector per sphere (zero where `v` has none: a state without spins).
void vectors(std::string& out, const char* name, const std::vector<Vec3>& v, std::size_t n) {
    open_array(out, "Float64", name, 3);
    for (std::size_t k = 0; k < n; ++k)
        for (int a = 0; a < 3; ++a) put(out, k < v.size() ? v[k][a] : 0.0);
    close_array(out);
}

/// The XML attribute text of a file name: the characters XML gives meaning to, escaped.
std::string xml_attribute(const std::string& text) {
    std::string out;
    for (char c : text) {
        switch (c) {
        case '&':
            out += "&amp;";
            break;
        case '"':
            out += "&quot;";
            break;
        case '<':
            out += "&lt;";
            break;
        case '>':
            out += "&gt;";
            break;
        default:
            out += c;
        }
    }
    return out;
}

const char* tail = "</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";

} // namespace

std::string particles_vtu(const jobs::SampleSnapshot& s, const std::vector<Vec3>* displacement) {
    const std::size_t n = s.position.size();
    std::string out = head();
    field_data(out, s);
    out += piece(n, n);
    out += "<PointData Scalars=\"radius_m\">\n";
    open_array(out, "Float64", "radius_m", 1);
    for (double r : s.radius) put(out, r);
    close_array(out);
    open_array(out, "Int32", "coordination", 1);
    for (int z : s.coordination) put(out, std::int64_t(z));
    close_array(out);
    open_array(out, "Float64", "mean_stress_kPa", 1);
    for (double p : s.mean_stress_Pa) put(out, p / 1e3);
    close_array(out);
    open_array(out, "Int64", "id", 1);
    for (std::size_t k = 0; k < n; ++k) put(out, std::int64_t(k));
    close_array(out);
    vectors(out, "angular_velocity_rad_s", s.angvel, n);
    if (displacement) vectors(out, "displacement_m", *displacement, n);
    out += "</PointData>\n";
    points(out, s.position);
    cells(out, n, 1, 1);
    return out + tail;
}

std::string contacts_vtu(const jobs::SampleSnapshot& s) {
    const std::size_t m = s.contacts.size();
    std::vector<Vec3> ends;
    ends.reserve(2 * m);
    for (const auto& c : s.contacts) {
        ends.push_back(s.position[c.i]);
        ends.push_back(s.position[c.i] + c.branch);
    }
    std::string out = head();
    field_data(out, s);
    out += piece(2 * m, m);
    out += "<CellData Scalars=\"normal_force_N\">\n";
    open_array(out, "Float64", "normal_force_N", 1);
    for (const auto& c : s.contacts) put(out, c.normal_force);
    close_array(out);
    open_array(out, "Float64", "force_N", 3);
    for (const auto& c : s.contacts)
        for (int a = 0; a < 3; ++a) put(out, c.force[a]);
    close_array(out);
    open_array(out, "Int64", "i", 1);
    for (const auto& c : s.contacts) put(out, std::int64_t(c.i));
    close_array(out);
    open_array(out, "Int64", "j", 1);
    for (const auto& c : s.contacts) put(out, std::int64_t(c.j));
    close_array(out);
    out += "</CellData>\n";
    points(out, ends);
    cells(out, m, 2, 3);
    return out + tail;
}

std::string pvd_collection(const std::vector<PvdEntry>& entries) {
    std::string out = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
                      "byte_order=\"LittleEndian\">\n<Collection>\n";
    for (const PvdEntry& e : entries) {
        out += "<DataSet timestep=\"";
        std::string t;
        put(t, e.time);
        t.pop_back(); // put's separator
        out += t + "\" group=\"\" part=\"0\" file=\"" + xml_attribute(e.file) + "\"/>\n";
    }
    return out + "</Collection>\n</VTKFile>\n";
}

} // namespace vsl::analysis
