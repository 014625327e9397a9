#include "engine/contact_params.hpp"

#include <cmath>

namespace vsl {

namespace {
void need(std::vector<std::string>& out, bool ok, const char* field, const char* range) {
    if (!ok) out.push_back(std::string(field) + " must be " + range);
}
} // namespace

std::vector<std::string> ContactParams::validate() const {
    std::vector<std::string> p;
    need(p, std::isfinite(young_c) && young_c > 0 && young_c <= 1e13, "young_c", "in (0, 1e13] Pa");
    need(p, std::isfinite(alpha_t) && alpha_t > 0 && alpha_t <= 10, "alpha_t", "in (0, 10]");
    need(p, std::isfinite(alpha_r) && alpha_r >= 0 && alpha_r <= 1e3, "alpha_r", "in [0, 1000]");
    need(p, std::isfinite(mu_min) && mu_min >= 0 && mu_min <= 100, "mu_min", "in [0, 100]");
    need(p, std::isfinite(mu_max) && mu_max >= 0 && mu_max <= 100, "mu_max", "in [0, 100]");
    need(p, !(mu_min > mu_max), "mu_min", "<= mu_max");
    need(p, std::isfinite(sigma_c_ref) && sigma_c_ref > 0, "sigma_c_ref", "> 0 Pa");
    need(p, std::isfinite(eta_r) && eta_r >= 0 && eta_r <= 100, "eta_r", "in [0, 100]");
    need(p, std::isfinite(sigma_adhesion) && sigma_adhesion >= 0 && sigma_adhesion <= 1e12,
         "sigma_adhesion", "in [0, 1e12] Pa");
    need(p, std::isfinite(constant_mu) && constant_mu >= 0 && constant_mu <= 100, "constant_mu",
         "in [0, 100]");
    return p;
}

std::vector<std::string> IntegratorParams::validate() const {
    std::vector<std::string> p;
    need(p, std::isfinite(density) && density > 0, "density", "> 0 kg/m^3");
    need(p, std::isfinite(damping) && damping >= 0 && damping < 1, "damping", "in [0, 1)");
    need(p, std::isfinite(density_scale) && density_scale >= 1 && density_scale <= 1e12,
         "density_scale", "in [1, 1e12]");
    need(p,
         std::isfinite(rotational_inertia_scale) && rotational_inertia_scale >= 1 &&
             rotational_inertia_scale <= 1e6,
         "rotational_inertia_scale", "in [1, 1e6]");
    need(p, std::isfinite(dt_safety) && dt_safety > 0 && dt_safety <= 1, "dt_safety", "in (0, 1]");
    need(p, std::isfinite(fixed_dt) && fixed_dt >= 0, "fixed_dt", ">= 0 s (0: use the estimate)");
    need(p, std::isfinite(skin_factor) && skin_factor > 0 && skin_factor <= 2, "skin_factor",
         "in (0, 2]");
    need(p, threads >= 1 && threads <= 1024, "threads", "in [1, 1024]");
    return p;
}

} // namespace vsl
