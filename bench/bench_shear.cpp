// Throughput benchmark: a dense periodic packing sheared at a constant axial strain rate, the
// same scene as the peers in bench/peers (YADE, LAMMPS). See bench/README.md.
//
//   bench_shear PACKING [--steps N] [--warmup W] [--dt DT] [--threads-list 1,2] [--rate R]
//               [--mu MU] [--skin-factor F] [--repeat K] [--no-features] [--no-stages]
//
// Scene (matches bench/peers/*.py|*.in|peerlib.py):
//   cell strain rate along z: -rate (compression, true strain rate, default 0.01 1/s) through
//   the controller (axes[2] = rate(R)); x and y at strain rate 0 (fixed lateral dimensions);
//   Table 1 contact law, density 2650, Cundall damping 0.2, no density scaling;
//   fixed dt = 0.5 sqrt(m_min / kn_max), kn_max = Ec r_max (peerlib.default_dt);
//   Verlet skin = r_min (LAMMPS skin, 2 x YADE's verletDist = 0.5 r_min).
// Every configuration starts from the packing file (fresh scene), runs W untimed steps, then N
// timed steps.
#include "engine/measure.hpp"
#include "engine/packing_io.hpp"
#include "engine/scene.hpp"
#include "engine/spatial_order.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

struct Options {
    std::string packing;
    long steps = 2000;
    long warmup = 200;
    double dt = 0; // 0: peer rule
    std::vector<int> threads{1, 2};
    double rate = 0.01;     // 1/s, compression along z
    double mu = 0.5;        // constant friction of the configs without Eq. 4 (peers: 0.5)
    double skin_factor = 0; // 0: skin = r_min (peers)
    double adhesion = 1e3;  // Pa, sigma_A of the +adhesion config
    int repeat = 1;         // best of K timed runs per configuration
    bool features = true;
    bool stages = true;
    // The engine's slab-major Morton order, as it gives generated and imported packings.
    bool sort = true;
};

[[noreturn]] void usage(const char* msg) {
    std::fprintf(stderr,
                 "error: %s\nusage: bench_shear PACKING [--steps N=2000] [--warmup W=200 (>= 1)] "
                 "[--dt DT (s)] [--threads-list 1,2] [--rate R=0.01] [--mu MU=0.5] "
                 "[--skin-factor F] [--adhesion PA=1000] [--repeat K=1] [--no-features] "
                 "[--no-stages] [--no-sort]\n",
                 msg);
    std::exit(2);
}

Options parse_args(int argc, char** argv) {
    Options o;
    for (int k = 1; k < argc; ++k) {
        const std::string a = argv[k];
        auto value = [&]() -> std::string {
            if (k + 1 >= argc) usage(("missing value after " + a).c_str());
            return argv[++k];
        };
        try {
            if (a == "--steps")
                o.steps = std::stol(value());
            else if (a == "--warmup")
                o.warmup = std::stol(value());
            else if (a == "--dt")
                o.dt = std::stod(value());
            else if (a == "--rate")
                o.rate = std::stod(value());
            else if (a == "--mu")
                o.mu = std::stod(value());
            else if (a == "--skin-factor")
                o.skin_factor = std::stod(value());
            else if (a == "--adhesion")
                o.adhesion = std::stod(value());
            else if (a == "--repeat")
                o.repeat = std::stoi(value());
            else if (a == "--no-features")
                o.features = false;
            else if (a == "--no-stages")
                o.stages = false;
            else if (a == "--no-sort")
                o.sort = false;
            else if (a == "--threads-list") {
                o.threads.clear();
                std::stringstream ss(value());
                std::string t;
                while (std::getline(ss, t, ',')) o.threads.push_back(std::stoi(t));
            } else if (a.size() > 1 && a[0] == '-')
                usage(("unknown option " + a).c_str());
            else if (o.packing.empty())
                o.packing = a;
            else
                usage(("unexpected argument " + a).c_str());
        } catch (const std::logic_error&) {
            usage(("bad value for " + a).c_str());
        }
    }
    if (o.packing.empty()) usage("no packing file");
    if (o.steps < 1 || o.warmup < 1 || o.repeat < 1 || o.threads.empty()) usage("bad counts");
    for (int t : o.threads)
        if (t < 1) usage("thread counts must be >= 1");
    return o;
}

double wall_now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}
double cpu_now() {
    timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

struct Config {
    std::string name;
    bool rolling, eq4, adhesion;
    int threads;
};

struct Result {
    Config cfg;
    double seconds = 0, cpu_seconds = 0;
    double p_start = 0, p_end = 0, z_start = 0, z_end = 0;
    std::int64_t rebuilds = 0;
    std::size_t pairs = 0;
    double rate() const;
    double cpu_rate() const { return double(particles) * double(steps) / cpu_seconds; }
    std::size_t particles = 0;
    long steps = 0;
};
double Result::rate() const {
    return double(particles) * double(steps) / seconds;
}

vsl::ContactParams contact_for(const Config& c, const Options& o) {
    vsl::ContactParams cp; // Table 1
    if (!c.rolling) cp.alpha_r = 0;
    if (!c.eq4) {
        cp.use_constant_mu = true;
        cp.constant_mu = o.mu;
    }
    cp.sigma_adhesion = c.adhesion ? o.adhesion : 0.0;
    return cp;
}

vsl::Scene make_scene(const vsl::Packing& p, const Config& c, const Options& o, double dt,
                      double skin_factor) {
    vsl::Cell cell;
    cell.h = p.h;
    cell.h_ref = p.h;
    vsl::IntegratorParams ip; // density 2650, damping 0.2, density_scale 1
    ip.fixed_dt = dt;
    ip.skin_factor = skin_factor;
    ip.threads = c.threads;
    vsl::Scene s(cell, p.positions, p.radii, contact_for(c, o), ip);
    s.controller.enabled = true;
    s.controller.axes[0] = vsl::AxisControl::rate(0);
    s.controller.axes[1] = vsl::AxisControl::rate(0);
    s.controller.axes[2] = vsl::AxisControl::rate(o.rate);
    return s;
}

/// Times every configuration `repeat` times, round by round (each round runs them all once, in
/// order), and keeps each one's fastest run: a slow phase of a shared machine then falls on
/// all configurations alike instead of on whichever ran first.
std::vector<Result> run_configs(const vsl::Packing& p, const std::vector<Config>& configs,
                                const Options& o, double dt, double skin_factor) {
    std::vector<Result> best(configs.size());
    for (int rep = 0; rep < o.repeat; ++rep)
        for (std::size_t k = 0; k < configs.size(); ++k) {
            const Config& c = configs[k];
            vsl::Scene s = make_scene(p, c, o, dt, skin_factor);
            s.run(o.warmup);
            Result r;
            r.cfg = c;
            r.particles = s.particles.size();
            r.steps = o.steps;
            r.p_start = vsl::mean_stress(s);
            r.z_start = vsl::connectivity(s).z;
            const std::int64_t rb0 = s.rebuild_count;
            const double w0 = wall_now(), c0 = cpu_now();
            s.run(o.steps);
            r.seconds = wall_now() - w0;
            r.cpu_seconds = cpu_now() - c0;
            r.rebuilds = s.rebuild_count - rb0;
            r.p_end = vsl::mean_stress(s);
            r.z_end = vsl::connectivity(s).z;
            r.pairs = s.contacts.size();
            if (rep == 0 || r.seconds < best[k].seconds) best[k] = r;
        }
    return best;
}

void print_result(const Result& r, const Result* plain) {
    char ratio[32] = "-";
    if (plain)
        std::snprintf(ratio, sizeof ratio, "%.3f/%.3f", r.rate() / plain->rate(),
                      r.cpu_rate() / plain->cpu_rate());
    std::printf("%-10s %3d %9.3f %6.2f %10.4g %10.4g %11s %5lld %8zu %5.2f/%-5.2f %8.4g %8.4g\n",
                r.cfg.name.c_str(), r.cfg.threads, r.seconds, r.cpu_seconds / r.seconds, r.rate(),
                r.cpu_rate(), ratio, static_cast<long long>(r.rebuilds), r.pairs, r.z_start,
                r.z_end, r.p_start, r.p_end);
    const double rel = std::abs(r.p_end - r.p_start) / std::max(1.0, std::abs(r.p_start));
    if (!std::isfinite(r.p_end) || rel > 0.5)
        std::printf("WARNING: %s: mean stress moved from %.4g to %.4g Pa (unstable?)\n",
                    r.cfg.name.c_str(), r.p_start, r.p_end);
    std::fflush(stdout);
}

void print_header() {
    std::printf("%-10s %3s %9s %6s %10s %10s %11s %5s %8s %11s %8s %8s\n", "config", "thr",
                "seconds", "cpu/wl", "p-steps/s", "p-st/cpu-s", "/plain w/cpu", "rebld", "pairs",
                "z start/end", "p0 (Pa)", "p1 (Pa)");
}

// One run of the full model with the four stages of Scene::step() timed separately (same order
// as Scene::step: neighbours -> forces -> controller -> integrate).
void stage_breakdown(const vsl::Packing& p, const Options& o, double dt, double skin_factor,
                     int threads) {
    const Config c{"full", true, true, false, threads};
    vsl::Scene s = make_scene(p, c, o, dt, skin_factor);
    s.run(o.warmup);
    double t[4] = {0, 0, 0, 0};
    const std::int64_t rb0 = s.rebuild_count;
    const double w0 = wall_now();
    for (long k = 0; k < o.steps; ++k) {
        double a = wall_now();
        s.update_neighbours();
        double b = wall_now();
        s.compute_step_forces();
        double c2 = wall_now();
        s.apply_controller();
        double d = wall_now();
        s.integrate();
        double e = wall_now();
        t[0] += b - a;
        t[1] += c2 - b;
        t[2] += d - c2;
        t[3] += e - d;
    }
    const double total = wall_now() - w0;
    // affine_stiffness alone (what apply_controller refreshes every stiffness_every steps)
    const int reps = 50;
    const double a0 = wall_now();
    volatile double sink = 0;
    for (int k = 0; k < reps; ++k) sink = sink + s.affine_stiffness()(0, 0);
    const double t_aff = (wall_now() - a0) / reps;
    const long rebuilds = static_cast<long>(s.rebuild_count - rb0);
    std::printf(
        "\n# stage breakdown, full model, %d thread(s), %ld steps (%ld rebuilds), %.3f s:\n",
        threads, o.steps, rebuilds, total);
    const char* names[4] = {
        "update_neighbours (check + rebuilds)", "compute_forces (contact kernel)",
        "apply_controller (incl. affine_stiffness)", "integrate (gather + damping + update)"};
    for (int k = 0; k < 4; ++k)
        std::printf("  %-44s %8.3f s  %5.1f %%  %8.2f us/step\n", names[k], t[k],
                    100 * t[k] / total, 1e6 * t[k] / o.steps);
    std::printf("  %-44s %8.3f ms per call, x%ld calls (every %d steps) = %.3f s\n",
                "affine_stiffness()", 1e3 * t_aff, o.steps / s.controller.stiffness_every,
                s.controller.stiffness_every,
                t_aff * double(o.steps / s.controller.stiffness_every));
    if (rebuilds > 0)
        std::printf("  %-44s %8.3f ms per rebuild (approx., whole stage / rebuilds)\n",
                    "neighbour rebuild", 1e3 * t[0] / double(rebuilds));
    std::fflush(stdout);
}

/// The packing as read, for the header.
struct Geometry {
    std::size_t n;
    double r_min, r_max, r_mean, p, z;
};

void print_run_header(const Options& o, const Geometry& g, double dt, double dt_peer,
                      double dt_crit, double skin_factor) {
    const vsl::IntegratorParams defaults;
    std::printf("# bench_shear: %s\n", o.packing.c_str());
    std::printf("# particles=%zu r_min=%.4g r_max=%.4g r_mean=%.4g m; packing as read: p=%.4g Pa "
                "z=%.3f\n",
                g.n, g.r_min, g.r_max, g.r_mean, g.p, g.z);
    std::printf("# dt=%.6e s (%s; peer rule 0.5*sqrt(m_min/(Ec r_max)) = %.6e s); engine "
                "critical_time_step (full model) = %.6e s, dt/critical = %.3f\n",
                dt, o.dt > 0 ? "given" : "peer rule", dt_peer, dt_crit, dt / dt_crit);
    std::printf("# shear: controller axes[2] = rate(%g) (z compression, 1/s), axes[0,1] = "
                "rate(0); damping %.2g, density %.0f, density_scale 1\n",
                o.rate, defaults.damping, defaults.density);
    std::printf("# skin = %.4g m (skin_factor %.4f of r_mean%s); warm-up %ld steps untimed, then "
                "%ld timed steps, best of %d (rounds: every configuration once per round)\n",
                skin_factor * g.r_mean, skin_factor, o.skin_factor > 0 ? "" : " = r_min, as peers",
                o.warmup, o.steps, o.repeat);
    const char* wait = std::getenv("OMP_WAIT_POLICY");
    const char* spin = std::getenv("GOMP_SPINCOUNT");
    std::printf("# OMP_WAIT_POLICY=%s GOMP_SPINCOUNT=%s (as set when the program started: "
                "libgomp reads them before main)\n",
                wait ? wait : "(unset)", spin ? spin : "(unset)");
    std::printf("# sphere order: %s\n",
                o.sort ? "slab-major Morton order (the engine's order for imported packings)"
                       : "as in the file (--no-sort)");
    std::printf("# configs: full = rolling + Eq.4 (Table 1); plain = no rolling, constant mu=%g; "
                "+rolling = rolling, constant mu (the peers' physics); +adhesion = full + "
                "sigma_A=%g Pa\n",
                o.mu, o.adhesion);
    if (dt > dt_crit)
        std::printf("# note: dt exceeds the engine's critical_time_step() (the network's linear "
                    "limit by Lanczos times its margin, engine/critical_step.hpp); the stress "
                    "check below shows whether the run stayed stable\n");
    std::fflush(stdout);
}

/// The timed results by thread count, then the features' costs against plain; returns the rows
/// of the RESULT lines.
std::vector<Result> report(const std::vector<Result>& timed, std::size_t thread_configs,
                           bool features) {
    std::vector<Result> results;
    std::printf("\n# full model by thread count\n");
    print_header();
    for (std::size_t k = 0; k < thread_configs; ++k) {
        print_result(timed[k], nullptr);
        results.push_back(timed[k]);
    }
    const Result* r1 = nullptr;
    const Result* r2 = nullptr;
    for (const auto& r : results) {
        if (r.cfg.threads == 1 && !r1) r1 = &r;
        if (r.cfg.threads == 2 && !r2) r2 = &r;
    }
    if (r1 && r2)
        std::printf("speed-up 1->2 threads (full): %.3f (target >= 1.8)\n",
                    r2->rate() / r1->rate());

    if (features) {
        std::printf("\n# feature cost, 1 thread (ratio = particle-steps/s relative to plain, by "
                    "wall / by CPU time)\n");
        print_header();
        const Result plain = timed[thread_configs];
        for (std::size_t k = thread_configs; k < timed.size(); ++k) {
            Result r = timed[k];
            const Config& c = r.cfg;
            print_result(r, &plain);
            r.cfg.name = c.name == "+eq4"        ? "rolling_eq4"
                         : c.name == "+rolling"  ? "rolling"
                         : c.name == "+adhesion" ? "rolling_eq4_adhesion"
                                                 : "plain";
            results.push_back(r);
        }
    }
    return results;
}

} // namespace

int main(int argc, char** argv) {
    const Options o = parse_args(argc, argv);
    std::ifstream in(o.packing);
    if (!in) {
        std::fprintf(stderr, "error: cannot read %s\n", o.packing.c_str());
        return 1;
    }
    std::stringstream text;
    text << in.rdbuf();
    vsl::Packing p;
    try {
        p = vsl::parse_packing(text.str());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s: %s\n", o.packing.c_str(), e.what());
        return 1;
    }
    if (o.sort) vsl::sort_spatially(p);
    const std::size_t n = p.radii.size();
    const double r_min = *std::min_element(p.radii.begin(), p.radii.end());
    const double r_max = *std::max_element(p.radii.begin(), p.radii.end());
    double r_mean = 0;
    for (double r : p.radii) r_mean += r / double(n);

    const vsl::ContactParams table1;
    const vsl::IntegratorParams defaults;
    // peerlib.default_dt: lightest sphere against the stiffest contact (two largest spheres).
    const double m_min = defaults.density * 4.0 / 3.0 * vsl::pi * r_min * r_min * r_min;
    const double dt_peer = 0.5 * std::sqrt(m_min / (table1.young_c * r_max));
    const double dt = o.dt > 0 ? o.dt : dt_peer;
    const double skin_factor = o.skin_factor > 0 ? o.skin_factor : r_min / r_mean;

    const Config full1{"full", true, true, false, 1};
    double dt_crit = 0, p_file = 0, z_file = 0;
    {
        vsl::Scene s = make_scene(p, full1, o, dt, skin_factor);
        s.compute_forces();
        s.refresh_time_step(); // the network's estimate, now that its contacts are listed
        dt_crit = s.critical_time_step();
        p_file = vsl::mean_stress(s);
        z_file = vsl::connectivity(s).z;
    }
    print_run_header(o, Geometry{n, r_min, r_max, r_mean, p_file, z_file}, dt, dt_peer, dt_crit,
                     skin_factor);
    std::fflush(stdout);

    std::vector<Config> configs;
    for (int t : o.threads) {
        Config c = full1;
        c.threads = t;
        configs.push_back(c);
    }
    const std::size_t thread_configs = configs.size();
    if (o.features)
        for (const Config& c : std::vector<Config>{{"plain", false, false, false, 1},
                                                   {"+rolling", true, false, false, 1},
                                                   {"+eq4", true, true, false, 1},
                                                   {"+adhesion", true, true, true, 1}})
            configs.push_back(c);
    const std::vector<Result> timed = run_configs(p, configs, o, dt, skin_factor);

    const std::vector<Result> results = report(timed, thread_configs, o.features);
    if (o.stages)
        for (int t : o.threads) stage_breakdown(p, o, dt, skin_factor, t);

    std::printf("\n");
    for (const auto& r : results)
        std::printf("RESULT code=vsl config=%s threads=%d particles=%zu steps=%ld seconds=%.4g "
                    "particle_steps_per_s=%.3g cpu_seconds=%.4g\n",
                    r.cfg.name.c_str(), r.cfg.threads, r.particles, r.steps, r.seconds, r.rate(),
                    r.cpu_seconds);
    return 0;
}
