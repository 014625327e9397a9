#include "engine/critical_step.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace vsl {

double contact_omega2(const ContactParams& cp, double ri, double rj, double ai, double aj,
                      double inv_mi, double inv_mj, double inv_ii, double inv_ij) {
    const double kn = cp.young_c * 2 * ri * rj / (ri + rj); // Eqs. 6, 9
    const double kt = cp.alpha_t * kn;                      // Eq. 9
    const double kr = cp.rolling() ? cp.alpha_r * ri * rj * kt : 0.0;
    // B M^-1 B^T of the contact's relative displacement and rotation, in the frame (n, t1, t2):
    // the normal part is decoupled; each tangential displacement couples with the rolling
    // rotation about the other tangent through the levers.
    const double a = inv_mi + inv_mj;
    const double b = ai * ai * inv_ii + aj * aj * inv_ij;
    const double d = inv_ii + inv_ij;
    const double c = aj * inv_ij - ai * inv_ii;
    const double p = kt * (a + b), q = kr * d, o2 = kt * kr * c * c;
    const double tangential = 0.5 * (p + q) + std::sqrt(0.25 * (p - q) * (p - q) + o2);
    return std::max(kn * a, tangential);
}

double lone_contact_omega2(const ContactParams& cp, double r, double inv_m, double inv_i) {
    return contact_omega2(cp, r, r, r, r, inv_m, inv_m, inv_i, inv_i);
}

double StepEstimate::omega2() const {
    return std::max(floor, network + added_max);
}

namespace {

/// One touching contact, linearised about the current configuration.
struct Link {
    Index i, j;
    Vec3 n; ///< unit normal, from i to j
    double ai, aj, kn, kt, kr;
};

std::vector<Link> links_of(const Particles& p, const ContactList& c, const Cell& cell,
                           const ContactParams& cp, const std::vector<std::uint8_t>& springs) {
    const auto shifts = cell.shift_vectors();
    const bool rolling = cp.rolling();
    std::vector<Link> links;
    for (std::size_t k = 0; k < c.size(); ++k) {
        if (!springs[k]) continue;
        const Index i = c.i[k], j = c.j[k];
        const Vec3 d = p.pos[j] - p.pos[i] + shifts[c.shift[k]];
        const double dist = d.norm();
        if (!(dist > 0)) continue;
        const double ri = p.radius[i], rj = p.radius[j];
        const double delta = ri + rj - dist;
        const double kn = cp.young_c * c.r_mean[k]; // Eq. 9
        const double kt = cp.alpha_t * kn;
        links.push_back({i, j, d / dist, ri - 0.5 * delta, rj - 0.5 * delta, kn, kt,
                         rolling ? cp.alpha_r * ri * rj * kt : 0.0});
    }
    return links;
}

/// y = M^-1/2 K M^-1/2 x over the links, x and y six values per sphere (translation, rotation).
/// K is the Hessian of the springs' energy 1/2 kn (D.n)^2 + 1/2 kt |P D|^2 + 1/2 kr |P R|^2,
/// D = u_j - u_i - (ai w_i + aj w_j) x n the relative displacement of the contact point (as the
/// kernel's relative velocity, Eq. 2) and R = w_j - w_i the relative rotation (Eq. 7).
void apply(const std::vector<Link>& links, const std::vector<double>& sm,
           const std::vector<double>& si, const std::vector<double>& x, std::vector<double>& y) {
    std::fill(y.begin(), y.end(), 0.0);
    const auto at = [](const std::vector<double>& v, Index p, int o) {
        return Vec3(v[6 * p + o], v[6 * p + o + 1], v[6 * p + o + 2]);
    };
    const auto add = [](std::vector<double>& v, Index p, int o, const Vec3& f) {
        for (int a = 0; a < 3; ++a) v[6 * p + o + a] += f[a];
    };
    for (const Link& l : links) {
        const Vec3 ui = sm[l.i] * at(x, l.i, 0), uj = sm[l.j] * at(x, l.j, 0);
        const Vec3 wi = si[l.i] * at(x, l.i, 3), wj = si[l.j] * at(x, l.j, 3);
        const Vec3 d = uj - ui - (l.ai * wi + l.aj * wj).cross(l.n);
        const double dn = d.dot(l.n);
        const Vec3 ft = l.kt * (d - dn * l.n);
        const Vec3 f = l.kn * dn * l.n + ft; // on i
        const Vec3 nxft = l.n.cross(ft);
        Vec3 m = Vec3::Zero();
        if (l.kr > 0) {
            const Vec3 rot = wj - wi;
            m = l.kr * (rot - rot.dot(l.n) * l.n);
        }
        add(y, l.i, 0, -sm[l.i] * f);
        add(y, l.j, 0, sm[l.j] * f);
        add(y, l.i, 3, -si[l.i] * (l.ai * nxft + m));
        add(y, l.j, 3, -si[l.j] * (l.aj * nxft - m));
    }
}

double dot(const std::vector<double>& a, const std::vector<double>& b) {
    double s = 0;
    for (std::size_t k = 0; k < a.size(); ++k) s += a[k] * b[k];
    return s;
}

/// A fixed start vector (splitmix64 of the index), so that the estimate is reproducible.
std::vector<double> start_vector(std::size_t n) {
    std::vector<double> v(n);
    for (std::size_t k = 0; k < n; ++k) {
        std::uint64_t z = (k + 1) * 0x9E3779B97F4A7C15ULL;
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
        z ^= z >> 31;
        v[k] = static_cast<double>(z >> 11) * 0x1.0p-53 - 0.5;
    }
    return v;
}

/// The Lanczos start: the fixed vector, or the warm one plus the fixed one at the same norm
/// (see network_omega2), normalised.
std::vector<double> first_vector(std::size_t n, const LanczosStart& start) {
    std::vector<double> q = start_vector(6 * n);
    const std::vector<double>* warm = start.warm;
    if (warm && warm->size() == q.size()) {
        const double scale = 1.0 / std::sqrt(dot(q, q)); // the warm vector has norm 1
        for (std::size_t k = 0; k < q.size(); ++k) q[k] = (*warm)[k] + scale * q[k];
    }
    const double norm = std::sqrt(dot(q, q));
    for (double& v : q) v /= norm;
    return q;
}

/// Lanczos on M^-1/2 K M^-1/2 with the mass scalings sm (translations) and si (rotations); a
/// zero scaling holds that freedom (its rows and columns vanish).
NetworkOmega2 lanczos(const std::vector<Link>& links, const std::vector<double>& sm,
                      const std::vector<double>& si, const LanczosStart& start, int max_iterations,
                      double rel_tol) {
    NetworkOmega2 out;
    out.contacts = links.size();
    if (links.empty()) return out;
    const std::size_t n = sm.size();
    std::vector<double> q = first_vector(n, start), q_prev(6 * n, 0.0), w(6 * n);
    std::vector<double> basis; // the Lanczos vectors, for the Ritz vector
    std::vector<double> alpha, beta;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig;
    for (int k = 0; k < max_iterations; ++k) {
        if (start.ritz_vector) basis.insert(basis.end(), q.begin(), q.end());
        apply(links, sm, si, q, w);
        const double a = dot(q, w);
        const double b_prev = beta.empty() ? 0.0 : beta.back();
        for (std::size_t m = 0; m < w.size(); ++m) w[m] -= a * q[m] + b_prev * q_prev[m];
        const double b = std::sqrt(dot(w, w));
        alpha.push_back(a);
        const auto kk = static_cast<Eigen::Index>(alpha.size());
        Eigen::VectorXd diag = Eigen::Map<Eigen::VectorXd>(alpha.data(), kk);
        Eigen::VectorXd sub =
            beta.empty() ? Eigen::VectorXd() : Eigen::Map<Eigen::VectorXd>(beta.data(), kk - 1);
        eig.computeFromTridiagonal(diag, sub, Eigen::ComputeEigenvectors);
        out.ritz = eig.eigenvalues()(kk - 1);
        // The residual of the Ritz pair: ||A y - theta y|| = beta_k |s_k| (Golub & Van Loan
        // 10.1.4); an eigenvalue lies within it of theta.
        const double residual = b * std::abs(eig.eigenvectors()(kk - 1, kk - 1));
        out.value = out.ritz + residual;
        out.iterations = k + 1;
        if (residual <= rel_tol * out.ritz || b <= 1e-12 * out.ritz) break;
        beta.push_back(b);
        q_prev.swap(q);
        for (std::size_t m = 0; m < w.size(); ++m) q[m] = w[m] / b;
    }
    if (start.ritz_vector) {
        // y = Q s for the largest Ritz pair, normalised.
        std::vector<double>& y = *start.ritz_vector;
        y.assign(6 * n, 0.0);
        const auto kk = static_cast<Eigen::Index>(alpha.size());
        for (Eigen::Index k = 0; k < kk; ++k) {
            const double s = eig.eigenvectors()(k, kk - 1);
            const double* qk = basis.data() + static_cast<std::size_t>(k) * 6 * n;
            for (std::size_t m = 0; m < y.size(); ++m) y[m] += s * qk[m];
        }
        const double norm = std::sqrt(dot(y, y));
        if (norm > 0)
            for (double& v : y) v /= norm;
    }
    return out;
}

/// The mass scalings of the particles: sqrt(1/m) and sqrt(1/I), or zero for a held freedom.
void mass_scalings(const Particles& p, bool translations, bool rotations, std::vector<double>& sm,
                   std::vector<double>& si) {
    const std::size_t n = p.size();
    sm.assign(n, 0.0);
    si.assign(n, 0.0);
    for (std::size_t k = 0; k < n; ++k) {
        if (translations) sm[k] = std::sqrt(p.inv_mass[k]);
        if (rotations) si[k] = std::sqrt(p.inv_inertia[k]);
    }
}

} // namespace

NetworkOmega2 network_omega2(const Particles& p, const ContactList& c, const Cell& cell,
                             const ContactParams& cp, const LanczosStart& start, int max_iterations,
                             double rel_tol) {
    std::vector<double> sm, si;
    mass_scalings(p, true, true, sm, si);
    return lanczos(links_of(p, c, cell, cp, start.springs ? *start.springs : c.touching), sm, si,
                   start, max_iterations, rel_tol);
}

double rotational_inertia_balance(const Particles& p, const ContactList& c, const Cell& cell,
                                  const ContactParams& cp) {
    const std::vector<Link> links = links_of(p, c, cell, cp, c.touching);
    std::vector<double> sm, si;
    mass_scalings(p, true, false, sm, si);
    const double translations = lanczos(links, sm, si, {}, 60, 1e-3).value;
    mass_scalings(p, false, true, sm, si);
    const double rotations = lanczos(links, sm, si, {}, 60, 1e-3).value;
    return translations > 0 ? std::max(1.0, rotations / translations) : 1.0;
}

} // namespace vsl
