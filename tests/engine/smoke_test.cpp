#include "engine/scene.hpp"
#include <catch2/catch.hpp>
TEST_CASE("scene builds", "[engine]") {
    vsl::Cell cell;
    cell.h = vsl::Mat3::Identity() * 0.01;
    vsl::Scene s(cell, {vsl::Vec3(0.004, 0.005, 0.005), vsl::Vec3(0.0059, 0.005, 0.005)},
                 {0.001, 0.001}, vsl::ContactParams{}, vsl::IntegratorParams{});
    s.run(10);
    REQUIRE(s.contacts.size() == 1);
}
