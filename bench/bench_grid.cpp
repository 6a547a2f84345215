#include "bench_grid.hpp"

#include <photonmap/quality.hpp>


#include <functional>
#include <sstream>

namespace pm::bench {

namespace {

template <class T>
std::string label(const std::string& knob, T v) {
    std::ostringstream s;
    s << knob << "=" << v;
    return s.str();
}

template <class T>
void sweep(std::vector<Config>& out, const std::string& knob, const std::vector<T>& values,
           const std::function<void(Config&, T)>& set) {
    for (T v : values) {
        Config c{label(knob, v), knob, double(v), {}, {}};
        set(c, v);
        out.push_back(c);
    }
}

} // namespace

std::vector<Config> full_grid() {
    std::vector<Config> g;
    sweep<std::uint64_t>(g, "global_photons", {10'000, 50'000, 1'000'000},
                         [](Config& c, std::uint64_t v) { c.photons.global_photons = v; });
    sweep<std::uint64_t>(g, "caustic_photons", {200'000, 5'000'000},
                         [](Config& c, std::uint64_t v) { c.photons.caustic_photons = v; });
    sweep<int>(g, "caustic_k", {16, 256}, [](Config& c, int v) { c.render.caustic_k = v; });
    sweep<double>(g, "caustic_radius", {0.0075, 0.03},
                  [](Config& c, double v) { c.render.caustic_radius = v; });
    sweep<int>(g, "gather_rays", {1, 2, 8}, [](Config& c, int v) { c.render.gather_rays = v; });
    sweep<int>(g, "spp", {1, 4, 36}, [](Config& c, int v) { c.render.spp = v; });
    // The joint ladder: photons, samples and gather rays grow together (spp is
    // the first pass; max_spp and adaptive_error keep the library's defaults).
    // The presets are no longer rungs of it: they are the "quality" sweep below.
    struct Rung { std::uint64_t g, c; int spp, gather; };
    const Rung ladder[] = {{20'000, 100'000, 1, 1},     {50'000, 300'000, 4, 1},   {50'000, 500'000, 4, 2},
                           {100'000, 1'000'000, 9, 2},  {200'000, 2'000'000, 16, 4}, {300'000, 3'000'000, 25, 4},
                           {500'000, 5'000'000, 36, 8}};
    // The quality presets as pm::apply_quality sets them (adaptive sampling included).
    int q = 0;
    for (const std::string& name : pm::quality_names()) {
        if (pm::is_progressive_quality(name)) continue; // one frame per configuration here
        Config c{"quality=" + name, "quality", double(q++), {}, {}};
        pm::apply_quality(name, c.photons, c.render);
        g.push_back(c);
    }
    int i = 0;
    for (const Rung& r : ladder) {
        Config c{label("ladder", i), "ladder", double(i), {}, {}};
        c.photons.global_photons = r.g;
        c.photons.caustic_photons = r.c;
        c.render.spp = r.spp;
        c.render.gather_rays = r.gather;
        g.push_back(c);
        ++i;
    }
    return g;
}

std::vector<Config> smoke_grid() {
    std::vector<Config> g;
    // Paired comparison: the pixel streams do not depend on photon counts,
    // so every rung sees the same camera samples and only the maps differ.
    const std::uint64_t globals[] = {1'000, 10'000, 100'000};
    for (int i = 0; i < 3; ++i) {
        Config c{label("smoke", i), "ladder", double(i), {}, {}};
        c.photons.global_photons = globals[i];
        c.photons.caustic_photons = globals[i] * 10;
        c.render.spp = 4;
        c.render.gather_rays = 8;
        g.push_back(c);
    }
    return g;
}

std::vector<Config> effects_grid() {
    Config automatic{"caustics=auto", "effects", 0, {}, {}};
    Config forced{"caustics=on", "effects", 1, {}, {}};
    forced.photons.caustics = Toggle::on;
    return {automatic, forced};
}

} // namespace pm::bench
