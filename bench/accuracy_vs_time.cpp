// Accuracy versus time: renders a scene over a grid of settings and records
// wall time per phase and the error against a reference image, per seed.
//
//   accuracy_vs_time --scene S.gltf --reference R.exr [--regions regions.json]
//                    [--grid full|smoke|effects] [--seeds N] [--width N]
//                    [--out results.csv] [--append] [--sweeps a,b] [--configs a,b] [--threads N]
// --smoke = --grid smoke --width 128 --seeds 2, and exits non-zero unless the
// error falls as photons grow.
#include "bench_args.hpp"
#include "bench_grid.hpp"
#include "process_stats.hpp"

#include <photonmap/photonmap.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

namespace {

struct Options {
    std::string scene, reference, regions, out = "accuracy_vs_time.csv", grid = "full";
    std::string sweeps;  // comma-separated sweep names to run (empty: all)
    std::string configs; // comma-separated configuration names, e.g. ladder=4 (empty: all)
    bool append = false;
    int seeds = 2, width = 512, threads = 0;
    bool smoke = false;
};

Options parse(int argc, char** argv) {
    Options o;
    pm::bench::ArgList args(argc, argv);
    while (args.next()) {
        if (args.is("--scene")) o.scene = args.value();
        else if (args.is("--reference")) o.reference = args.value();
        else if (args.is("--regions")) o.regions = args.value();
        else if (args.is("--out")) o.out = args.value();
        else if (args.is("--grid")) o.grid = args.value();
        else if (args.is("--seeds")) o.seeds = args.int_value();
        else if (args.is("--width")) o.width = args.int_value();
        else if (args.is("--threads")) o.threads = args.int_value();
        else if (args.is("--smoke")) o.smoke = true;
        else if (args.is("--sweeps")) o.sweeps = "," + args.value() + ",";
        else if (args.is("--configs")) o.configs = "," + args.value() + ",";
        else if (args.is("--append")) o.append = true;
        else args.unknown();
    }
    if (o.smoke) {
        o.grid = "smoke";
        o.width = 128;
        o.seeds = 2;
    }
    if (o.scene.empty()) throw pm::SettingsError("--scene is required");
    return o;
}

double phase(const pm::PhaseTimings& t, const std::string& name) {
    for (const auto& [n, s] : t)
        if (n == name) return s;
    return 0.0;
}

} // namespace

int main(int argc, char** argv) try {
    const Options opt = parse(argc, argv);
    using Clock = std::chrono::steady_clock;
    auto t0 = Clock::now();
    const auto scene = pm::Scene::load(opt.scene);
    const double t_load = std::chrono::duration<double>(Clock::now() - t0).count();
    const std::string key = std::filesystem::path(opt.scene).stem().string();

    std::optional<pm::Image> reference;
    std::vector<std::pair<std::string, pm::PixelRect>> regions;
    if (!opt.reference.empty()) {
        pm::Image full = pm::read_exr(opt.reference);
        reference = full.width == opt.width ? full : pm::downsample(full, full.width / opt.width);
        if (!opt.regions.empty()) regions = pm::read_regions(opt.regions, key, opt.width, opt.width);
    }

    std::vector<pm::bench::Config> grid = opt.grid == "smoke"     ? pm::bench::smoke_grid()
                                          : opt.grid == "effects" ? pm::bench::effects_grid()
                                                                  : pm::bench::full_grid();
    if (!opt.sweeps.empty())
        std::erase_if(grid, [&](const pm::bench::Config& c) { return opt.sweeps.find("," + c.sweep + ",") == std::string::npos; });
    if (!opt.configs.empty())
        std::erase_if(grid, [&](const pm::bench::Config& c) { return opt.configs.find("," + c.name + ",") == std::string::npos; });
    const bool header = !opt.append || !std::filesystem::exists(opt.out);
    std::ofstream csv(opt.out, opt.append ? std::ios::app : std::ios::trunc);
    if (header) csv << "scene,config,sweep,value,seed,width,global_photons,caustic_photons,global_k,caustic_k,caustic_radius,"
           "gather_rays,spp,global_stored,caustic_stored,t_load,t_global_trace,t_global_kd,t_irradiance,"
           "t_caustic_trace,t_caustic_kd,t_build,t_camera,t_direct,t_specular,t_caustic,t_indirect,t_photons_view,"
           "t_render,t_cold_total,cpu_build,cpu_render,bytes_maps,rmse,relmse";
    if (header) {
        for (const auto& [name, r] : regions) csv << ",rmse_" << name;
        csv << "\n";
    }

    std::map<int, double> mean_rmse; // for the smoke check
    const pm::BuildOptions build_opts{{}, nullptr, {opt.threads}};
    const pm::RenderOptions render_opts{{}, nullptr, {opt.threads}};
    for (std::size_t ci = 0; ci < grid.size(); ++ci) {
        for (int seed = 1; seed <= opt.seeds; ++seed) {
            pm::bench::Config c = grid[ci];
            c.photons.seed = std::uint64_t(seed);
            c.render.seed = std::uint64_t(seed);
            c.render.width = c.render.height = opt.width;

            t0 = Clock::now();
            const double c0 = pm::bench::cpu_seconds();
            const auto maps = pm::PhotonMaps::build(*scene, c.photons, build_opts);
            const double t_build = std::chrono::duration<double>(Clock::now() - t0).count();
            const double c1 = pm::bench::cpu_seconds();
            // A cached re-render costs exactly the render: the maps are reused as they are.
            const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), c.render, render_opts);
            const double c2 = pm::bench::cpu_seconds();
            const double t_render = phase(f.timings, "render total");
            const auto& ms = maps->stats();

            double err = -1, rel = -1;
            std::vector<double> region_err;
            if (reference) {
                const pm::Image& img = f.layer(pm::Layer::combined);
                err = pm::rmse(img, *reference);
                rel = pm::relative_mse(img, *reference);
                for (const auto& [name, r] : regions) region_err.push_back(pm::rmse(img, *reference, r));
            }
            csv << key << "," << c.name << "," << c.sweep << "," << c.value << "," << seed << "," << opt.width << ","
                << c.photons.global_photons << "," << c.photons.caustic_photons << "," << c.photons.global_k << ","
                << c.render.caustic_k << "," << c.render.caustic_radius << "," << c.render.gather_rays << ","
                << c.render.spp << "," << ms.global_stored << "," << ms.caustic_stored << "," << t_load << ","
                << phase(ms.timings, "global photon tracing") << "," << phase(ms.timings, "global kd-tree") << ","
                << phase(ms.timings, "irradiance precompute") << "," << phase(ms.timings, "caustic photon tracing")
                << "," << phase(ms.timings, "caustic kd-tree") << "," << t_build << ","
                << phase(f.timings, "render: camera rays") << "," << phase(f.timings, "render: direct") << ","
                << phase(f.timings, "render: specular") << "," << phase(f.timings, "render: caustic") << ","
                << phase(f.timings, "render: indirect") << "," << phase(f.timings, "render: photons view") << ","
                << t_render << "," << t_load + t_build + t_render << "," << c1 - c0 << "," << c2 - c1 << "," << maps->bytes() << "," << err << ","
                << rel;
            for (double e : region_err) csv << "," << e;
            csv << "\n" << std::flush;
            mean_rmse[int(ci)] += err / opt.seeds;
            std::fprintf(stderr, "%-28s seed %d  build %6.2fs (cpu %6.2f)  render %6.2fs (cpu %6.2f)  rmse %.4f\n",
                         c.name.c_str(), seed, t_build, c1 - c0, t_render, c2 - c1, err);
        }
    }
    if (opt.smoke && reference) {
        for (std::size_t i = 1; i < grid.size(); ++i)
            if (!(mean_rmse[int(i)] < mean_rmse[int(i - 1)])) {
                std::fprintf(stderr, "FAIL: error did not fall as photons grew (%s %.4f -> %s %.4f)\n",
                             grid[i - 1].name.c_str(), mean_rmse[int(i - 1)], grid[i].name.c_str(),
                             mean_rmse[int(i)]);
                return 1;
            }
        std::fprintf(stderr, "smoke ok: error falls as photons grow\n");
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
}
