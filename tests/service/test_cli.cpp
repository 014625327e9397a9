// The `vsl` command line: run (exit 2 listing every problem of an invalid spec; a valid one runs
// and prints its id), show (summary; a series as CSV), demo (serves, submits through the API,
// prints the q-eps1 curve).
#include "engine/packing_io.hpp"
#include "service_fixtures.hpp"

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

using namespace vsl::service::test;

namespace {

void write(const std::string& path, const std::string& text) {
    std::ofstream(path) << text;
}

} // namespace

TEST_CASE("vsl run: an invalid spec lists every problem and exits 2", "[service][cli]") {
    TempDir dir;
    write(dir.file("bad.json"),
          R"({"kind":"drained","bogus":1,"axial_strain_max":-1,"sample":{"id":4}})");
    const Run r = run_vsl(dir, "run bad.json");
    INFO(r.err);
    CHECK(r.code == 2);
    CHECK(r.err.find("3 problems") != std::string::npos);
    CHECK(r.err.find("bogus:") != std::string::npos);
    CHECK(r.err.find("axial_strain_max:") != std::string::npos);
    CHECK(r.err.find("sample.id:") != std::string::npos);
    write(dir.file("broken.json"), "{\"kind\": ");
    CHECK(run_vsl(dir, "run broken.json").code == 2);
    CHECK(run_vsl(dir, "run missing.json").code == 2);
    CHECK(run_vsl(dir, "frobnicate").code == 2);
    CHECK(run_vsl(dir, "run").code == 2);
}

TEST_CASE("vsl run stores the job, vsl show prints it and exports a series", "[service][cli]") {
    TempDir dir;
    write(dir.file("spec.json"), small_spec().dump());
    const Run r = run_vsl(dir, "run spec.json --db lab.db");
    INFO(r.err);
    REQUIRE(r.code == 0);
    CHECK(r.out == "1\n");
    CHECK(r.err.find("100%") != std::string::npos); // the progress bar (one line a tenth here)
    CHECK(std::filesystem::exists(dir.file("lab.db")));

    const Run show = run_vsl(dir, "show 1 --db lab.db");
    INFO(show.err);
    REQUIRE(show.code == 0);
    CHECK(show.out.find("job 1  drained  done") == 0);
    CHECK(show.out.find("q_peak_kPa") != std::string::npos);
    CHECK(show.out.find("main:") != std::string::npos);
    // the start, 5 along the loading (the default) and the end
    CHECK(show.out.find("snapshots: 7 of its test") != std::string::npos);

    const Run csv = run_vsl(dir, "show 1 --db lab.db --csv main --columns eps1,q_kPa");
    REQUIRE(csv.code == 0);
    CHECK(csv.out.rfind("eps1,q_kPa\n", 0) == 0);
    CHECK(std::count(csv.out.begin(), csv.out.end(), '\n') > 15); // a row per chunk at most
    CHECK(run_vsl(dir, "show 2 --db lab.db").code == 1);
    CHECK(run_vsl(dir, "show 1 --db none.db").code == 1);
    CHECK_FALSE(std::filesystem::exists(dir.file("none.db"))); // show creates nothing
    CHECK(run_vsl(dir, "show 1 --db lab.db --csv nope").code == 1);

    // a generation job's sample as packing text, read back: every sphere and the cell, and a
    // job imports it; a test that made its own sample gives its end state (its last snapshot)
    json generation = small_spec()["sample"]["generate"];
    generation["kind"] = "generate";
    write(dir.file("generate.json"), generation.dump());
    REQUIRE(run_vsl(dir, "run generate.json --db lab.db").out == "2\n");
    const Run pack = run_vsl(dir, "show 2 --db lab.db --packing pack.txt");
    INFO(pack.err);
    REQUIRE(pack.code == 0);
    std::stringstream text;
    text << std::ifstream(dir.file("pack.txt")).rdbuf();
    CHECK(text.str().find("\n# vsl job 2: sample 1 (made by job 2)\n") != std::string::npos);
    const vsl::Packing p = vsl::parse_packing(text.str());
    CHECK(p.radii.size() == 300);
    CHECK(p.h.determinant() > 0);
    json imported = small_spec();
    imported["sample"] = {{"packing", text.str()}};
    write(dir.file("imported.json"), imported.dump());
    CHECK(run_vsl(dir, "run imported.json --db lab.db").code == 0);
    CHECK(run_vsl(dir, "show 2 --db lab.db --packing no/such/dir/pack.txt").code == 1);
    const Run end = run_vsl(dir, "show 1 --db lab.db --packing test.txt");
    CHECK(end.code == 0);
    CHECK(end.err.find("from the end state at record") != std::string::npos);

    // the default database is ./vsl.db
    CHECK(run_vsl(dir, "run spec.json").code == 0);
    CHECK(std::filesystem::exists(dir.file("vsl.db")));
}

TEST_CASE("vsl demo serves, submits through the API and prints the q-eps1 curve",
          "[service][cli]") {
    TempDir dir;
    const Run r = run_vsl(dir, "demo --no-serve --port 0 --workers 1");
    INFO(r.err);
    INFO(r.out);
    REQUIRE(r.code == 0);
    CHECK(r.err.find("submitted") != std::string::npos);
    CHECK(r.out.find("q-eps1 curve of job 1") != std::string::npos);
    CHECK(r.out.find("eps1 [%]") != std::string::npos);
    CHECK(r.out.find('*') != std::string::npos);
    CHECK(std::filesystem::exists(dir.file("vsl.db")));
    CHECK(std::filesystem::exists(dir.file("vsl.db.token")));
}

TEST_CASE("the same generate job run twice stores the same sample, byte for byte",
          "[service][cli]") {
    // Two processes: a checkpoint's bytes must not carry what their heaps held (struct padding).
    TempDir dir;
    write(dir.file("gen.json"), R"({"kind":"generate","spheres":150,"seed":3,
        "target_porosity":0.4,"p0_kPa":200,"numerics":{"inertial_number":0.01,
        "density_scale":100}})");
    std::vector<std::vector<std::uint8_t>> bytes;
    for (const char* db : {"one.db", "two.db"}) {
        const Run r = run_vsl(dir, std::string("run gen.json --db ") + db);
        INFO(r.err);
        REQUIRE(r.code == 0);
        vsl::db::Store store(dir.file(db));
        const auto ids = store.samples_of_job(1);
        REQUIRE(ids.size() == 1);
        bytes.push_back(store.get_sample(ids.front())->packing);
    }
    REQUIRE(bytes[0].size() > 1000);
    CHECK(bytes[0] == bytes[1]);
}
