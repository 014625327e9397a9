// Bit-identity check for engine optimisations: runs fixed scenes with every kernel variant and
// prints state_hash, stress and energy ledger as exact hex. Two builds agree bit for bit when
// their outputs are equal (diff). Not a test: the numbers depend on compiler and flags, so they
// are compared between builds on one machine, not against stored values.
//
//   state_hashes [PACKING] [--steps N=300] [--cloud N=1500]
//
// Scenes: the packing (e.g. bench/peers/data/dense10k.txt, in the engine's space order, as
// bench_shear) at the bench's strain rate, N steps; and a loose cloud compressed fast
// (density-scaled) until it carries load and then further with energy tracking on, which exercises
// rebuilds, contacts opening and closing, sliding and adhesive bonds. Each at 1 and 2 threads.
#include "engine/checkpoint.hpp"
#include "engine/cloud.hpp"
#include "engine/measure.hpp"
#include "engine/packing_io.hpp"
#include "engine/scene.hpp"
#include "engine/spatial_order.hpp"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

namespace {

struct Variant {
    const char* name;
    bool rolling, eq4;
    double adhesion;
};
const Variant variants[] = {{"plain", false, false, 0},
                            {"rolling", true, false, 0},
                            {"rolling_eq4", true, true, 0},
                            {"rolling_eq4_adhesion", true, true, 1e4}};

vsl::ContactParams params(const Variant& v) {
    vsl::ContactParams cp;
    if (!v.rolling) cp.alpha_r = 0;
    if (!v.eq4) {
        cp.use_constant_mu = true;
        cp.constant_mu = 0.5;
    }
    cp.sigma_adhesion = v.adhesion;
    return cp;
}

std::uint64_t bits(double x) {
    std::uint64_t u;
    std::memcpy(&u, &x, sizeof u);
    return u;
}

void report(const char* scene, const Variant& v, int threads, const vsl::Scene& s) {
    const vsl::Mat3 sig = s.stress();
    std::uint64_t sh = 0;
    for (int k = 0; k < 9; ++k) sh = sh * 1099511628211ULL ^ bits(sig.data()[k]);
    const auto& e = s.energy;
    std::printf("%-6s %-22s thr=%d steps=%lld rebuilds=%lld pairs=%zu hash=%016llx "
                "stress=%016llx energy=%016llx,%016llx,%016llx,%016llx,%016llx\n",
                scene, v.name, threads, static_cast<long long>(s.step_count),
                static_cast<long long>(s.rebuild_count), s.contacts.size(),
                static_cast<unsigned long long>(vsl::state_hash(s)),
                static_cast<unsigned long long>(sh),
                static_cast<unsigned long long>(bits(e.boundary_work)),
                static_cast<unsigned long long>(bits(e.damping)),
                static_cast<unsigned long long>(bits(e.sliding)),
                static_cast<unsigned long long>(bits(e.rolling)),
                static_cast<unsigned long long>(bits(e.broken)));
    std::fflush(stdout);
}

} // namespace

int main(int argc, char** argv) {
    std::string packing;
    long steps = 300;
    long cloud = 1500;
    for (int k = 1; k < argc; ++k) {
        const std::string a = argv[k];
        if (a == "--steps" && k + 1 < argc)
            steps = std::stol(argv[++k]);
        else if (a == "--cloud" && k + 1 < argc)
            cloud = std::stol(argv[++k]);
        else
            packing = a;
    }

    if (!packing.empty()) {
        std::ifstream in(packing);
        std::stringstream text;
        text << in.rdbuf();
        vsl::Packing p = vsl::parse_packing(text.str());
        vsl::sort_spatially(p);
        vsl::Cell cell;
        cell.h = p.h;
        cell.h_ref = p.h;
        for (const auto& v : variants)
            for (int threads : {1, 2}) {
                vsl::IntegratorParams ip;
                ip.fixed_dt = 6.560015e-08;
                ip.skin_factor = 0.5465;
                ip.threads = threads;
                vsl::Scene s(cell, p.positions, p.radii, params(v), ip);
                s.controller.enabled = true;
                s.controller.axes[0] = vsl::AxisControl::rate(0);
                s.controller.axes[1] = vsl::AxisControl::rate(0);
                s.controller.axes[2] = vsl::AxisControl::rate(0.01);
                s.run(steps);
                report("pack", v, threads, s);
            }
    }

    if (cloud > 0) {
        // Loaded state as in tests/engine/test_packing.cpp, then a further compression.
        vsl::Rng rng(7);
        const vsl::Packing p =
            vsl::random_cloud(cloud, vsl::SizeDistribution::hostun_rf(), 0.62, rng);
        vsl::Cell cell;
        cell.h = p.h;
        cell.h_ref = p.h;
        for (const auto& v : variants)
            for (int threads : {1, 2}) {
                vsl::IntegratorParams ip;
                ip.density_scale = 100;
                ip.threads = threads;
                vsl::Scene s(cell, p.positions, p.radii, params(v), ip);
                s.controller.enabled = true;
                for (auto& a : s.controller.axes) a = vsl::AxisControl::rate(100.0);
                while (vsl::connectivity(s).z < 4.0 && s.step_count < 100000) s.run(50);
                s.set_track_energy(true);
                // Unload along x, load along z: contacts open, slide and (adhesive) break.
                s.controller.axes[0] = vsl::AxisControl::rate(-20.0);
                s.controller.axes[2] = vsl::AxisControl::rate(40.0);
                s.run(2000);
                report("cloud", v, threads, s);
            }
    }
    return 0;
}
