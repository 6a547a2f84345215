#pragma once
// A piecewise-constant density over the unit square [0,1)^2 on an nu x nv grid
// of cells (row-major, row v = 0 first), sampled by inverting the marginal
// over rows and then the row's conditional (pbrt's Distribution2D). The
// environment light samples its image with it.
#include "distribution.hpp"

#include <glm/vec2.hpp>
#include <cstddef>
#include <vector>

namespace pm::detail {

class Distribution2D {
public:
    Distribution2D() = default;
    // weights.size() == nu * nv, each >= 0 (negative counts as 0).
    Distribution2D(const std::vector<double>& weights, std::size_t nu, std::size_t nv) : m_nu(nu), m_nv(nv) {
        std::vector<double> row_sums(nv, 0.0);
        m_rows.reserve(nv);
        for (std::size_t v = 0; v < nv; ++v) {
            const std::vector<double> row(weights.begin() + std::ptrdiff_t(v * nu),
                                          weights.begin() + std::ptrdiff_t((v + 1) * nu));
            m_rows.emplace_back(row);
            row_sums[v] = m_rows.back().total();
        }
        m_marginal = Distribution1D(row_sums);
    }

    // False when every weight is zero: then sample() must not be called.
    bool valid() const { return m_marginal.total() > 0.0; }
    std::size_t nu() const { return m_nu; }
    std::size_t nv() const { return m_nv; }

    struct Sample {
        glm::vec2 uv{0.0f};
        double pdf = 0.0; // density with respect to area on [0,1)^2
    };
    Sample sample(glm::vec2 u) const {
        double du = 0.0, dv = 0.0;
        const std::size_t v = m_marginal.sample(double(u.y), dv);
        const std::size_t iu = m_rows[v].sample(double(u.x), du);
        Sample s;
        s.uv = {float((double(iu) + du) / double(m_nu)), float((double(v) + dv) / double(m_nv))};
        // Guard against float rounding up to 1.
        s.uv.x = std::min(s.uv.x, 0x1.fffffep-1f);
        s.uv.y = std::min(s.uv.y, 0x1.fffffep-1f);
        s.pdf = cell_pdf(iu, v);
        return s;
    }
    // Density at uv (clamped into the square).
    double pdf(glm::vec2 uv) const {
        if (!valid()) return 0.0;
        const std::size_t iu = std::min(m_nu - 1, std::size_t(std::max(0.0f, uv.x) * float(m_nu)));
        const std::size_t v = std::min(m_nv - 1, std::size_t(std::max(0.0f, uv.y) * float(m_nv)));
        return cell_pdf(iu, v);
    }

private:
    double cell_pdf(std::size_t iu, std::size_t v) const {
        return m_marginal.pmf(v) * m_rows[v].pmf(iu) * double(m_nu) * double(m_nv);
    }

    std::size_t m_nu = 0, m_nv = 0;
    std::vector<Distribution1D> m_rows;
    Distribution1D m_marginal;
};

} // namespace pm::detail
