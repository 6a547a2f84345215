#pragma once
// Pearson chi-square goodness-of-fit with pooled low-expectation cells
// (as in pbrt's and Mitsuba's sampler tests).
#include <cmath>
#include <cstddef>
#include <sstream>
#include <string>
#include <vector>

namespace pm::test {

// Regularised upper incomplete gamma Q(a, x) (Numerical Recipes' series / continued fraction).
inline double gamma_q(double a, double x) {
    if (x <= 0.0) return 1.0;
    const double gln = std::lgamma(a);
    if (x < a + 1.0) {
        double sum = 1.0 / a, del = sum, ap = a;
        for (int n = 0; n < 1000; ++n) {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if (std::abs(del) < std::abs(sum) * 1e-14) break;
        }
        return 1.0 - sum * std::exp(-x + a * std::log(x) - gln);
    }
    double b = x + 1.0 - a, c = 1.0 / 1e-300, d = 1.0 / b, h = d;
    for (int i = 1; i < 1000; ++i) {
        const double an = -i * (i - a);
        b += 2.0;
        d = an * d + b;
        if (std::abs(d) < 1e-300) d = 1e-300;
        c = b + an / c;
        if (std::abs(c) < 1e-300) c = 1e-300;
        d = 1.0 / d;
        const double del = d * c;
        h *= del;
        if (std::abs(del - 1.0) < 1e-14) break;
    }
    return std::exp(-x + a * std::log(x) - gln) * h;
}

struct Chi2Result {
    double statistic = 0.0;
    int dof = 0;
    double p_value = 1.0;
    std::string table; // the histogram, for failure messages
};

// observed[i] counts vs expected[i] (same total); cells with expectation < 5 are pooled.
inline Chi2Result chi2_test(const std::vector<double>& observed, const std::vector<double>& expected) {
    Chi2Result r;
    double pooled_obs = 0.0, pooled_exp = 0.0;
    int cells = 0;
    std::ostringstream table;
    for (std::size_t i = 0; i < observed.size(); ++i) {
        table << i << ": obs " << observed[i] << " exp " << expected[i] << "\n";
        if (expected[i] < 5.0) {
            pooled_obs += observed[i];
            pooled_exp += expected[i];
            if (pooled_exp >= 5.0) {
                r.statistic += (pooled_obs - pooled_exp) * (pooled_obs - pooled_exp) / pooled_exp;
                pooled_obs = pooled_exp = 0.0;
                ++cells;
            }
            continue;
        }
        r.statistic += (observed[i] - expected[i]) * (observed[i] - expected[i]) / expected[i];
        ++cells;
    }
    if (pooled_exp > 0.0) {
        r.statistic += (pooled_obs - pooled_exp) * (pooled_obs - pooled_exp) / pooled_exp;
        ++cells;
    }
    r.dof = std::max(1, cells - 1);
    r.p_value = gamma_q(0.5 * r.dof, 0.5 * r.statistic);
    r.table = table.str();
    return r;
}

// Significance per test so that `tests` tests together reject a correct
// sampler with probability 1% (Sidak correction).
inline double sidak_alpha(int tests, double overall = 0.01) { return 1.0 - std::pow(1.0 - overall, 1.0 / tests); }

} // namespace pm::test
