#pragma once
// A discrete distribution over n items by weight, sampled by inverting its CDF.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace pm::detail {

class Distribution1D {
public:
    Distribution1D() = default;
    explicit Distribution1D(const std::vector<double>& weights) {
        m_cdf.resize(weights.size() + 1, 0.0);
        for (std::size_t i = 0; i < weights.size(); ++i)
            m_cdf[i + 1] = m_cdf[i] + std::max(0.0, weights[i]);
        m_total = m_cdf.back();
        if (m_total > 0.0)
            for (double& c : m_cdf) c /= m_total;
    }
    std::size_t size() const { return m_cdf.empty() ? 0 : m_cdf.size() - 1; }
    double total() const { return m_total; }
    double pmf(std::size_t i) const { return m_cdf[i + 1] - m_cdf[i]; }
    // u in [0,1): returns an item with nonzero weight.
    std::size_t sample(double u) const {
        const auto it = std::upper_bound(m_cdf.begin(), m_cdf.end(), u);
        std::size_t i = std::size_t(std::max<std::ptrdiff_t>(0, (it - m_cdf.begin()) - 1));
        i = std::min(i, size() - 1);
        while (i + 1 < size() && pmf(i) <= 0.0) ++i; // skip zero-weight items at the boundary
        return i;
    }
    // As sample(), and `within` receives where u fell inside the item's share,
    // in [0, 1): the continuous piecewise-constant inversion (Distribution2D).
    std::size_t sample(double u, double& within) const {
        const std::size_t i = sample(u);
        const double p = pmf(i);
        within = p > 0.0 ? std::clamp((u - m_cdf[i]) / p, 0.0, std::nextafter(1.0, 0.0)) : 0.5;
        return i;
    }

private:
    std::vector<double> m_cdf;
    double m_total = 0.0;
};

} // namespace pm::detail
