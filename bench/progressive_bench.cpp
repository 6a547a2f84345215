// Progressive photon mapping against a reference: after every pass, the
// running mean's wall time, its RMSE raw and net of the reference's own noise
// (sqrt(max(0, rmse^2 - residual^2))), its own error estimate, and per region
// the mean with its standard error over the passes.
//
//   progressive_bench --scene S.gltf --reference R.exr --residual 0.009
//                     [--regions regions.json] [--quality default] [--width 512]
//                     [--time-budget 300] [--max-passes N] [--threads N] [--json out.json]
//                     [--held a,b,c]  (also the RMSE over these regions only: the ones a
//                                      reference vouches for, e.g. cornell-plastic's)
#include "bench_args.hpp"
#include "process_stats.hpp"

#include <photonmap/photonmap.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace {

struct Options {
    std::string scene, reference, regions, json, quality = "default", held;
    double residual = 0.0, time_budget = 0.0;
    int width = 512, max_passes = 0, threads = 0;
};

Options parse(int argc, char** argv) {
    Options o;
    pm::bench::ArgList args(argc, argv);
    while (args.next()) {
        if (args.is("--scene")) o.scene = args.value();
        else if (args.is("--reference")) o.reference = args.value();
        else if (args.is("--regions")) o.regions = args.value();
        else if (args.is("--json")) o.json = args.value();
        else if (args.is("--quality")) o.quality = args.value();
        else if (args.is("--held")) o.held = "," + args.value() + ",";
        else if (args.is("--residual")) o.residual = args.double_value();
        else if (args.is("--time-budget")) o.time_budget = args.double_value();
        else if (args.is("--max-passes")) o.max_passes = args.int_value();
        else if (args.is("--width")) o.width = args.int_value();
        else if (args.is("--threads")) o.threads = args.int_value();
        else args.unknown();
    }
    if (o.scene.empty() || o.reference.empty()) throw pm::SettingsError("--scene and --reference are required");
    if (o.time_budget <= 0.0 && o.max_passes <= 0) o.max_passes = 16;
    return o;
}

double net_of(double rmse, double residual) { return std::sqrt(std::max(0.0, rmse * rmse - residual * residual)); }

// A region's per-pass means (recovered from the running means), for its
// mean's standard error over the passes after the first.
struct RegionTrack {
    std::string name;
    bool held = false;
    pm::PixelRect rect;
    glm::dvec3 reference{0.0};
    glm::dvec3 last_running{0.0};
    std::vector<double> pass_means; // luminance-free: mean of the three channels
};

} // namespace

int main(int argc, char** argv) try {
    const Options o = parse(argc, argv);
    if (!o.json.empty() && !std::ofstream(o.json, std::ios::app))
        throw pm::Error("--json " + o.json + ": cannot write (does its folder exist?)");
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    const auto scene = pm::Scene::load(o.scene);
    pm::Image reference = pm::read_exr(o.reference);
    const int factor = reference.width / o.width;
    if (factor > 1) reference = pm::downsample(reference, factor);
    // The reference's noise, stated at its own size, averages over each
    // factor x factor block of independent pixels.
    const double residual = o.residual / double(std::max(1, factor));
    pm::PhotonSettings ps;
    pm::RenderSettings rs;
    pm::apply_quality(o.quality, ps, rs);
    rs.width = reference.width;
    rs.height = reference.height;
    pm::BuildOptions bo;
    bo.threads.threads = o.threads;
    const auto maps = pm::PhotonMaps::build(*scene, ps, bo);
    const double build_seconds = std::chrono::duration<double>(Clock::now() - t0).count();

    std::vector<RegionTrack> regions;
    if (!o.regions.empty())
        for (const auto& [name, rect] : pm::read_regions(o.regions, std::filesystem::path(o.scene).stem().string(), rs.width, rs.height))
            regions.push_back({name, o.held.find("," + name + ",") != std::string::npos, rect,
                               pm::mean_rgb(reference, rect), glm::dvec3(0.0), {}});
    // RMSE over the held regions' pixels (they do not overlap).
    auto held_rmse = [&](const pm::Image& img) {
        double se = 0.0, px = 0.0;
        for (const RegionTrack& t : regions) {
            if (!t.held) continue;
            const double e = pm::rmse(img, reference, t.rect);
            const double n = double(t.rect.x1 - t.rect.x0) * double(t.rect.y1 - t.rect.y0);
            se += e * e * n;
            px += n;
        }
        return px > 0.0 ? std::sqrt(se / px) : -1.0;
    };

    pm::ProgressiveOptions po;
    po.render.threads.threads = o.threads;
    po.render.photons_view = false;
    po.max_passes = o.max_passes;
    po.time_budget = o.time_budget;
    nlohmann::json passes = nlohmann::json::array();
    po.on_pass = [&](const pm::Frame& f, const pm::PassReport& r) {
        const pm::Image& img = f.layer(pm::Layer::combined);
        const double e = pm::rmse(img, reference);
        for (RegionTrack& t : regions) {
            const glm::dvec3 m = pm::mean_rgb(img, t.rect);
            const glm::dvec3 pass = m * double(f.passes) - t.last_running * double(f.passes - 1);
            t.last_running = m;
            t.pass_means.push_back((pass.x + pass.y + pass.z) / 3.0);
        }
        passes.push_back({{"pass", f.passes},
                          {"elapsed_s", r.elapsed + build_seconds},
                          {"pass_s", r.pass_seconds},
                          {"cpu_s", pm::bench::cpu_seconds()},
                          {"load1", pm::bench::load_average()},
                          {"radius_scale", r.plan.radius_scale},
                          {"rmse", e},
                          {"rmse_net", net_of(e, residual)},
                          {"held_rmse", held_rmse(img)},
                          {"estimated_rmse", r.error.rmse},
                          {"estimated_noise", r.error.noise},
                          {"estimated_photon_map", r.error.photon_map}});
        std::fprintf(stderr, "pass %4d  %7.1f s  rmse %.4f  net %.4f  estimated %.4f\n", f.passes,
                     r.elapsed + build_seconds, e, net_of(e, residual), r.error.rmse);
        return true;
    };
    const pm::Frame f = pm::render_progressive(*scene, *maps, scene->camera(0), rs, po);
    const pm::Image& img = f.layer(pm::Layer::combined);
    nlohmann::json table = nlohmann::json::array();
    for (const RegionTrack& t : regions) {
        const glm::dvec3 m = pm::mean_rgb(img, t.rect);
        const double mean = (m.x + m.y + m.z) / 3.0, ref = (t.reference.x + t.reference.y + t.reference.z) / 3.0;
        // Standard error of the mean of the passes after the first (independent, alike).
        double se = 0.0;
        const std::size_t n = t.pass_means.size();
        if (n > 2) {
            double mu = 0.0, m2 = 0.0;
            for (std::size_t i = 1; i < n; ++i) mu += t.pass_means[i];
            mu /= double(n - 1);
            for (std::size_t i = 1; i < n; ++i) m2 += (t.pass_means[i] - mu) * (t.pass_means[i] - mu);
            se = std::sqrt(m2 / double(n - 2) / double(n));
        }
        table.push_back({{"region", t.name},
                         {"held", t.held},
                         {"mean", mean},
                         {"reference", ref},
                         {"ratio", ref > 0.0 ? mean / ref : 0.0},
                         {"standard_error", se}});
    }
    const double e = pm::rmse(img, reference), held = held_rmse(img);
    const nlohmann::json out = {{"scene", std::filesystem::path(o.scene).stem().string()},
                                {"quality", o.quality},
                                {"width", rs.width},
                                {"threads", o.threads},
                                {"residual", residual},
                                {"first_build_s", build_seconds},
                                {"passes", f.passes},
                                {"stopped_by", pm::to_string(f.stopped_by)},
                                {"rmse", e},
                                {"rmse_net", net_of(e, residual)},
                                {"held_rmse", held},
                                {"held_rmse_net", net_of(held, residual)},
                                {"curve", passes},
                                {"regions", table}};
    if (!o.json.empty()) {
        std::ofstream file(o.json);
        file << out.dump(1) << "\n";
        if (!file) throw pm::Error("--json " + o.json + ": cannot write");
    }
    std::cout << out["regions"].dump(1) << "\n";
    return 0;
} catch (const std::exception& e) {
    std::cerr << "progressive_bench: " << e.what() << "\n";
    return 1;
}
