// The reference CSV parser: header with units, separators, quotes, comments, missing values,
// and every problem reported at once with its line.
#include "analysis/reference_csv.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace vsl::analysis;
using vsl::jobs::Problem;

TEST_CASE("reference CSV: named columns with units, comments, CRLF", "[service][csv]") {
    std::vector<Problem> p;
    const auto csv = parse_reference_csv("\xEF\xBB\xBF# lab test 12\r\n"
                                         "eps1 [-], q_kPa [kPa] ,e\r\n"
                                         "\r\n"
                                         "0,0,0.61\r\n"
                                         "1e-3, +41.5 ,\r\n"
                                         "# a comment between rows\n"
                                         "0.002,nan,0.6\n",
                                         p);
    REQUIRE(p.empty());
    CHECK(csv.columns == std::vector<std::string>{"eps1", "q_kPa", "e"});
    CHECK(csv.units == std::vector<std::string>{"-", "kPa", ""});
    REQUIRE(csv.data.size() == 3);
    CHECK(csv.data[0] == std::vector<double>{0, 1e-3, 0.002});
    CHECK(csv.data[1][1] == 41.5);
    CHECK(std::isnan(csv.data[1][2]));
    CHECK(std::isnan(csv.data[2][1])); // empty field: missing value
}

TEST_CASE("reference CSV: semicolons, tabs and quoted fields", "[service][csv]") {
    std::vector<Problem> p;
    auto semi = parse_reference_csv("a [m];b\n1;2\n", p);
    REQUIRE(p.empty());
    CHECK(semi.data[1][0] == 2);
    auto tab = parse_reference_csv("a\tb [s]\n1\t2\n", p);
    REQUIRE(p.empty());
    CHECK(tab.units[1] == "s");
    auto quoted = parse_reference_csv("\"eps, axial [-]\",\"q \"\"dev\"\"\"\n\"1\",2\n", p);
    REQUIRE(p.empty());
    CHECK(quoted.columns[0] == "eps, axial");
    CHECK(quoted.columns[1] == "q \"dev\"");
    CHECK(quoted.data[0][0] == 1);
}

TEST_CASE("reference CSV: every problem at once, with its line", "[service][csv]") {
    std::vector<Problem> p;
    parse_reference_csv("x [m],x,,y [kPa\n1,2,3,4\n1,2\nfoo,1,2,3\n\"1,2,3,4\n", p);
    std::vector<std::string> fields;
    for (const auto& pr : p) fields.push_back(pr.field);
    CHECK(fields == std::vector<std::string>{"header", "header", "header", "line 3",
                                             "line 4, column x", "line 5"});
    p.clear();
    parse_reference_csv("# only a comment\n", p);
    REQUIRE(p.size() == 1);
    CHECK(p[0].field == "header");
    p.clear();
    parse_reference_csv("a,b\n", p);
    REQUIRE(p.size() == 1);
    CHECK(p[0].field == "data");
    p.clear();
    std::string many = "a\n";
    for (int i = 0; i < 100; ++i) many += "x\n";
    parse_reference_csv(many, p);
    CHECK(p.size() == max_csv_problems + 1); // the rest summed up in one line
}

TEST_CASE("format_csv round-trips doubles exactly", "[service][csv]") {
    const std::vector<double> v = {0.1, 1.0 / 3, -2.5e-300, 1e300, 5e-324, -0.0};
    const std::string text = format_csv({"v", "w"}, {v, v}, {"kPa", ""});
    CHECK(text.rfind("v [kPa],w\n", 0) == 0);
    std::vector<Problem> p;
    const auto back = parse_reference_csv(text, p);
    REQUIRE(p.empty());
    for (std::size_t i = 0; i < v.size(); ++i)
        CHECK(std::signbit(back.data[0][i]) == std::signbit(v[i]));
    CHECK(back.data[0] == v);
    CHECK(back.units[0] == "kPa");
}

TEST_CASE("reference CSV: a header that is not UTF-8 is a problem of the header",
          "[service][csv]") {
    // Column names are stored and served back in JSON, which holds only UTF-8 (a fuzzed
    // upload with 0xFF in a name made the server fail with a 500).
    for (const char* header :
         {"ep\xff\xffls [-],q", "eps [\xc0\xaf],q", "eps\xed\xa0\x80,q", "eps\xe2\x82,q"}) {
        std::vector<Problem> p;
        parse_reference_csv(std::string(header) + "\n0,1\n", p);
        INFO(header);
        REQUIRE(p.size() == 1);
        CHECK(p[0].field == "header");
        CHECK(p[0].message.find("not UTF-8") != std::string::npos);
    }
    std::vector<Problem> p;
    const ReferenceCsv ok = parse_reference_csv("\xce\xb5_1 [%],q \xf0\x9f\x99\x82\n0,1\n", p);
    CHECK(p.empty()); // Greek and four-byte characters are text
    REQUIRE(ok.columns.size() == 2);
    CHECK(ok.columns[0] == "\xce\xb5_1");
}
