#include <photonmap/error.hpp>
#include <photonmap/image_metrics.hpp>

#include <algorithm>
#include <cmath>

namespace pm {

namespace {

void check_same_size(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height)
        throw Error("image sizes differ: " + std::to_string(a.width) + "x" + std::to_string(a.height) + " vs " +
                    std::to_string(b.width) + "x" + std::to_string(b.height));
}

PixelRect clamp_rect(const Image& img, PixelRect r) {
    r.x0 = std::clamp(r.x0, 0, img.width);
    r.x1 = std::clamp(r.x1, r.x0, img.width);
    r.y0 = std::clamp(r.y0, 0, img.height);
    r.y1 = std::clamp(r.y1, r.y0, img.height);
    return r;
}

} // namespace

double rmse(const Image& a, const Image& b) { return rmse(a, b, PixelRect{0, 0, a.width, a.height}); }

double rmse(const Image& a, const Image& b, const PixelRect& rect) {
    check_same_size(a, b);
    const PixelRect r = clamp_rect(a, rect);
    double sum = 0.0;
    std::size_t n = 0;
    for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x)
            for (int c = 0; c < 3; ++c) {
                const std::size_t i = (std::size_t(y) * std::size_t(a.width) + std::size_t(x)) * 3 + std::size_t(c);
                const double d = double(a.rgb[i]) - double(b.rgb[i]);
                sum += d * d;
                ++n;
            }
    return n ? std::sqrt(sum / double(n)) : 0.0;
}

double relative_mse(const Image& a, const Image& b) {
    check_same_size(a, b);
    double sum = 0.0;
    for (std::size_t i = 0; i < a.rgb.size(); ++i) {
        const double d = double(a.rgb[i]) - double(b.rgb[i]);
        sum += d * d / (double(b.rgb[i]) * double(b.rgb[i]) + 1e-2);
    }
    return a.rgb.empty() ? 0.0 : sum / double(a.rgb.size());
}

glm::dvec3 mean_rgb(const Image& img, const PixelRect& rect) {
    const PixelRect r = clamp_rect(img, rect);
    glm::dvec3 sum(0.0);
    std::size_t n = 0;
    for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x) {
            const std::size_t i = (std::size_t(y) * std::size_t(img.width) + std::size_t(x)) * 3;
            sum += glm::dvec3(img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]);
            ++n;
        }
    return n ? sum / double(n) : sum;
}

glm::dvec3 mean_rgb(const Image& img) { return mean_rgb(img, PixelRect{0, 0, img.width, img.height}); }

Image downsample(const Image& src, int factor) {
    if (factor < 1 || src.width % factor || src.height % factor)
        throw Error("cannot downsample " + std::to_string(src.width) + "x" + std::to_string(src.height) + " by " +
                    std::to_string(factor));
    Image out(src.width / factor, src.height / factor);
    const double norm = 1.0 / (double(factor) * factor);
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x)
            for (int c = 0; c < 3; ++c) {
                double s = 0.0;
                for (int dy = 0; dy < factor; ++dy)
                    for (int dx = 0; dx < factor; ++dx)
                        s += src.rgb[(std::size_t(y * factor + dy) * std::size_t(src.width) +
                                      std::size_t(x * factor + dx)) * 3 + std::size_t(c)];
                out.rgb[(std::size_t(y) * std::size_t(out.width) + std::size_t(x)) * 3 + std::size_t(c)] =
                    float(s * norm);
            }
    return out;
}

bool all_finite_non_negative(const Image& img) {
    return std::all_of(img.rgb.begin(), img.rgb.end(), [](float v) { return std::isfinite(v) && v >= 0.0f; });
}

} // namespace pm
