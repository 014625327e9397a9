// `vsl regress SUITE_DIR`: the regression suite (regress/) run in this process.
#include "apps/vsl/commands.hpp"
#include "regress/regress.hpp"
#include "service/http/http.hpp"

#include <cstdio>

namespace vsl::cli {

int cmd_regress(const Args& a) {
    if (a.positional.size() != 1) throw UsageError("regress needs one SUITE_DIR");
    regress::RegressOptions o;
    o.suite_dir = a.positional[0];
    o.update = a.has("update");
    if (a.options.count("only")) o.only = service::split_list(a.options.at("only"));
    o.threads = int_option(a, "threads", 1, 1, 256);
    o.report_file = a.get("report", "");
    return regress::run_regress(o, stdout, stderr);
}

} // namespace vsl::cli
