// Units at the edge: a reference's strains and stresses in the series' units (fractions, kPa).
#include "analysis/reference_units.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace vsl::analysis;

namespace {

ReferenceCsv parsed(const char* text) {
    std::vector<vsl::jobs::Problem> problems;
    ReferenceCsv csv = parse_reference_csv(text, problems);
    REQUIRE(problems.empty());
    return csv;
}

} // namespace

TEST_CASE("strains in % or permil become fractions, stresses in Pa, MPa or GPa kPa",
          "[analysis][units]") {
    ReferenceCsv csv = parsed("eps1 [%],eps_v [‰],q_kPa [MPa],p_kPa [Pa],e,N\n"
                              "2,5,0.25,300000,0.7,3\n"
                              "nan,1,0.5,1000,0.69,4\n");
    std::vector<vsl::jobs::Problem> problems;
    const auto done = to_series_units(csv, problems);
    REQUIRE(problems.empty());
    REQUIRE(done.size() == 4);
    CHECK(done[0].column == "eps1");
    CHECK(done[0].from == "%");
    CHECK(done[0].factor == 0.01);
    CHECK(csv.data[0][0] == Approx(0.02));
    CHECK(std::isnan(csv.data[0][1])); // a missing value stays missing
    CHECK(csv.data[1][0] == Approx(0.005));
    CHECK(csv.data[2][1] == Approx(500));
    CHECK(csv.data[3][0] == Approx(300));
    CHECK(csv.units == std::vector<std::string>{"-", "-", "kPa", "kPa", "", ""});
    CHECK(csv.data[4][0] == 0.7); // not a strain or a stress: as it was
}

TEST_CASE("a unit that is no strain or stress is a problem naming its column",
          "[analysis][units]") {
    ReferenceCsv csv = parsed("eps1 [mm],q_kPa [N]\n1,2\n");
    std::vector<vsl::jobs::Problem> problems;
    to_series_units(csv, problems);
    REQUIRE(problems.size() == 2);
    CHECK(problems[0].field == "header");
    CHECK(problems[0].message.find("column eps1: 'mm'") != std::string::npos);
    CHECK(problems[1].message.find("Pa, kPa, MPa or GPa") != std::string::npos);
}
