#pragma once
// Error of an image against a reference, as the benchmarks and tests report it.
#include <photonmap/frame.hpp>
#include <glm/vec3.hpp>

namespace pm {

// Pixel rectangle [x0, x1) x [y0, y1), row 0 at the top.
struct PixelRect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

// Root mean squared difference over every channel of every pixel (in the rect
// when given). Throws pm::Error when sizes differ.
double rmse(const Image& image, const Image& reference);
double rmse(const Image& image, const Image& reference, const PixelRect& rect);
// Mean over pixels of squared error / (reference^2 + 1e-2), all channels.
double relative_mse(const Image& image, const Image& reference);
glm::dvec3 mean_rgb(const Image& image, const PixelRect& rect);
glm::dvec3 mean_rgb(const Image& image);
// True when every value is finite and >= 0.
bool all_finite_non_negative(const Image& image);
// Box-filters by an integer factor: a reference at 512^2 becomes the pixel
// footprint of a 128^2 render with factor 4. Throws pm::Error when the size
// is not a multiple of the factor.
Image downsample(const Image& image, int factor);

} // namespace pm

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace pm {

// Named rectangles from a regions.json ({"scene": {"name": [x0, y0, x1, y1]}})
// at its 512x512 coordinates, scaled to width x height. Throws pm::Error.
std::vector<std::pair<std::string, PixelRect>> read_regions(const std::filesystem::path& file,
                                                            const std::string& scene, int width = 512,
                                                            int height = 512);

} // namespace pm
