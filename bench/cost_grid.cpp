// Measured runs for the cost model (pm::estimate) and the frames' own error
// estimates (Frame::error), written as one JSON that bench/fit_cost_model.py
// fits and checks:
//   cost_grid --scene S.gltf[=REF.exr:RESIDUAL] ... --json out.json
//             [--builds 1e4,1e5,...] [--caustic-ratio 10] [--sizes 128,256,512]
//             [--qualities preview,default,final] [--decompose] [--smoke]
// builds   photon maps at each emitted count (global N, caustic ratio x N, as
//          the scene calls for): the phases' seconds, the map bytes and the
//          resident bytes the build added at its peak (sampled every 2 ms)
// frames   per quality preset: maps at the preset, then at each size a cold
//          frame (records filling) and a cached one; at the reference's size
//          the RMSE against the reference, raw and net of the reference's
//          residual, beside the frame's estimate of its error
// decompose  at the reference's size, the same maps with a second render
//          seed (sampling noise) and maps of a second photon seed (the maps'
//          share): what the estimate's two parts should each come to
// Every run records the model's prediction next to what was measured.
#include "bench_args.hpp"
#include "process_stats.hpp"

#include <photonmap/photonmap.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <malloc.h>
#include <unistd.h>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::size_t resident_bytes() {
    std::ifstream statm("/proc/self/statm");
    std::size_t pages = 0, resident = 0;
    statm >> pages >> resident;
    return resident * std::size_t(sysconf(_SC_PAGESIZE));
}

// Peak resident bytes above the level at construction, sampled on a thread.
class PeakSampler {
public:
    PeakSampler() : m_base(resident_bytes()), m_peak(m_base) {
        m_thread = std::thread([this] {
            while (!m_stop) {
                const std::size_t r = resident_bytes();
                if (r > m_peak) m_peak = r;
                std::this_thread::sleep_for(std::chrono::milliseconds(2));
            }
        });
    }
    std::size_t stop() {
        m_stop = true;
        m_thread.join();
        const std::size_t r = resident_bytes();
        return std::max(m_peak.load(), r) - m_base;
    }

private:
    std::size_t m_base;
    std::atomic<std::size_t> m_peak;
    std::atomic<bool> m_stop{false};
    std::thread m_thread;
};

struct SceneArg {
    std::string path;
    std::string reference;
    double residual = 0.0;
};

SceneArg parse_scene(const std::string& s) {
    SceneArg a;
    const auto eq = s.find('=');
    a.path = s.substr(0, eq);
    if (eq != std::string::npos) {
        const std::string rest = s.substr(eq + 1);
        const auto colon = rest.rfind(':');
        a.reference = rest.substr(0, colon);
        if (colon != std::string::npos) a.residual = std::stod(rest.substr(colon + 1));
    }
    return a;
}

std::vector<double> parse_list(const std::string& s) {
    std::vector<double> v;
    std::stringstream ss(s);
    for (std::string item; std::getline(ss, item, ',');) v.push_back(std::stod(item));
    return v;
}

std::vector<std::string> parse_names(const std::string& s) {
    std::vector<std::string> v;
    std::stringstream ss(s);
    for (std::string item; std::getline(ss, item, ',');) v.push_back(item);
    return v;
}

json profile_json(const pm::WorkProfile& w) {
    return {{"triangles", w.triangles},
            {"lights", w.lights},
            {"environment", w.environment},
            {"global_map", w.global_map},
            {"caustic_map", w.caustic_map},
            {"global_stored_per_emitted", w.global_stored_per_emitted},
            {"caustic_stored_per_emitted", w.caustic_stored_per_emitted},
            {"camera_glossy", w.camera_glossy},
            {"camera_specular", w.camera_specular},
            {"camera_miss", w.camera_miss},
            {"pilot_seconds", w.pilot_seconds}};
}

json timings_json(const pm::PhaseTimings& t) {
    json j = json::object();
    for (const auto& [name, s] : t) j[name] = s;
    return j;
}

double net_of_residual(double measured, double residual) {
    return std::sqrt(std::max(0.0, measured * measured - residual * residual));
}

json build_run(const pm::Scene& scene, const pm::PhotonSettings& ps) {
    const pm::WorkProfile work = pm::profile_work(scene, ps);
    const pm::BuildCost predicted = pm::estimate_build(work, ps);
    // Freed memory of earlier builds goes back to the system first, so that
    // the resident growth is this build's own.
    malloc_trim(0);
    PeakSampler sampler;
    const auto t0 = Clock::now();
    auto maps = pm::PhotonMaps::build(scene, ps);
    const double seconds = since(t0);
    const std::size_t peak = sampler.stop();
    const auto& st = maps->stats();
    return {{"global_photons", ps.global_photons},
            {"caustic_photons", ps.caustic_photons},
            {"profile", profile_json(work)},
            {"seconds", seconds},
            {"peak_bytes", peak},
            {"map_bytes", maps->bytes()},
            {"global_stored", st.global_stored},
            {"caustic_stored", st.caustic_stored},
            {"phases", timings_json(st.timings)},
            {"predicted",
             {{"seconds", predicted.seconds},
              {"peak_bytes", predicted.peak_bytes},
              {"map_bytes", predicted.map_bytes},
              {"global_stored", predicted.global_stored},
              {"caustic_stored", predicted.caustic_stored}}},
            {"load", pm::bench::load_average()}};
}

// Mean over pixels and channels of each present layer's squared value.
json layer_mean_squares(const pm::Frame& f) {
    json j = json::object();
    for (pm::Layer l : pm::kAllLayers) {
        if (!f.has(l)) continue;
        double s = 0.0;
        for (float v : f.layer(l).rgb) s += double(v) * double(v);
        j[pm::to_string(l)] = s / double(std::max<std::size_t>(1, f.layer(l).rgb.size()));
    }
    return j;
}

json frame_json(const pm::Frame& f, double seconds) {
    return {{"seconds", seconds},
            {"layer_mean_squares", layer_mean_squares(f)},
            {"mean_spp", f.mean_spp},
            {"error", {{"rmse", f.error.rmse}, {"noise", f.error.noise}, {"photon_map", f.error.photon_map},
                       {"probe_pixels", f.error.probe_pixels}}},
            {"phases", timings_json(f.timings)}};
}

} // namespace

int main(int argc, char** argv) {
    std::vector<SceneArg> scenes;
    std::vector<double> builds;
    std::vector<double> sizes{128, 256, 512};
    std::vector<std::string> qualities{"preview", "default", "final"};
    double caustic_ratio = 10.0;
    bool decompose = false, smoke = false;
    std::string out;
    try {
        pm::bench::ArgList args(argc, argv);
        while (args.next()) {
            if (args.is("--scene")) scenes.push_back(parse_scene(args.value()));
            else if (args.is("--builds")) builds = parse_list(args.value());
            else if (args.is("--sizes")) sizes = parse_list(args.value());
            else if (args.is("--qualities")) qualities = parse_names(args.value());
            else if (args.is("--caustic-ratio")) caustic_ratio = args.double_value();
            else if (args.is("--decompose")) decompose = true;
            else if (args.is("--smoke")) smoke = true;
            else if (args.is("--json")) out = args.value();
            else args.unknown();
        }
    } catch (const std::exception& e) {
        std::cerr << "cost_grid: " << e.what() << "\n";
        return 64;
    }
    if (scenes.empty()) {
        std::cerr << "usage: cost_grid --scene S.gltf[=REF.exr:RESIDUAL] ... [--builds N,...] [--sizes W,...]\n"
                     "                 [--qualities q,...] [--decompose] [--smoke] [--json out.json]\n";
        return 64;
    }
    if (smoke) {
        builds = {2e3, 2e4};
        sizes = {32, 64};
        qualities = {"preview"};
    }
    json doc = {{"bench", "cost_grid"},
                {"hardware_threads", std::thread::hardware_concurrency()},
                {"load_start", pm::bench::load_average()},
                {"builds", json::array()},
                {"frames", json::array()}};
    for (const SceneArg& sa : scenes) {
        const auto tl = Clock::now();
        auto scene = pm::Scene::load(sa.path);
        const double load_s = since(tl);
        std::cerr << sa.path << ": " << scene->triangle_count() << " triangles, loaded in " << load_s << " s\n";
        for (double n : builds) {
            pm::PhotonSettings ps;
            ps.global_photons = std::uint64_t(n);
            ps.caustic_photons = std::uint64_t(n * caustic_ratio);
            json r = build_run(*scene, ps);
            r["scene"] = sa.path;
            r["load_seconds"] = load_s;
            std::cerr << "  build " << n << ": " << r["seconds"].get<double>() << " s (predicted "
                      << r["predicted"]["seconds"].get<double>() << "), peak " << r["peak_bytes"].get<double>() / 1e6
                      << " MB (predicted " << r["predicted"]["peak_bytes"].get<double>() / 1e6 << ")\n";
            doc["builds"].push_back(r);
        }
        std::optional<pm::Image> reference;
        if (!sa.reference.empty()) reference = pm::read_exr(sa.reference);
        for (const std::string& q : qualities) {
            pm::PhotonSettings ps;
            pm::RenderSettings rs;
            pm::apply_quality(q, ps, rs);
            const pm::WorkProfile work = pm::profile_work(*scene, ps);
            for (double size : sizes) {
                // Fresh maps per size: the cold frame fills empty record caches.
                auto maps = pm::PhotonMaps::build(*scene, ps);
                rs.width = rs.height = int(size);
                const pm::FrameCost predicted = pm::estimate_frame(work, ps, rs);
                // As photonmapd renders a PNG frame: no photons view.
                pm::RenderOptions ro;
                ro.photons_view = false;
                auto t0 = Clock::now();
                const pm::Frame cold = pm::render(*scene, *maps, scene->camera(0), rs, ro);
                const double cold_s = since(t0);
                t0 = Clock::now();
                const pm::Frame cached = pm::render(*scene, *maps, scene->camera(0), rs, ro);
                const double cached_s = since(t0);
                json r = {{"scene", sa.path},
                          {"quality", q},
                          {"width", rs.width},
                          {"height", rs.height},
                          {"profile", profile_json(work)},
                          {"cold", frame_json(cold, cold_s)},
                          {"cached", frame_json(cached, cached_s)},
                          {"predicted",
                           {{"seconds", predicted.seconds},
                            {"cold_seconds", predicted.cold_seconds},
                            {"samples_per_pixel", predicted.samples_per_pixel},
                            {"rmse", predicted.rmse}}},
                          {"load", pm::bench::load_average()}};
                if (reference && reference->width == rs.width && reference->height == rs.height) {
                    const double raw = pm::rmse(cached.layer(pm::Layer::combined), *reference);
                    r["rmse_raw"] = raw;
                    r["reference_residual"] = sa.residual;
                    r["rmse_net"] = net_of_residual(raw, sa.residual);
                    if (decompose) {
                        pm::RenderSettings rs2 = rs;
                        rs2.seed = rs.seed + 1000;
                        const pm::Frame other_samples = pm::render(*scene, *maps, scene->camera(0), rs2, ro);
                        pm::PhotonSettings ps2 = ps;
                        ps2.seed = ps.seed + 1000;
                        auto maps2 = pm::PhotonMaps::build(*scene, ps2);
                        const pm::Frame other_maps = pm::render(*scene, *maps2, scene->camera(0), rs, ro);
                        const pm::Image& c = cached.layer(pm::Layer::combined);
                        r["noise_between_seeds"] = pm::rmse(c, other_samples.layer(pm::Layer::combined)) / std::sqrt(2.0);
                        r["maps_between_seeds"] = pm::rmse(c, other_maps.layer(pm::Layer::combined)) / std::sqrt(2.0);
                        r["other_maps_rmse_raw"] = pm::rmse(other_maps.layer(pm::Layer::combined), *reference);
                        r["other_maps_error"] = other_maps.error.rmse;
                    }
                }
                std::cerr << "  " << q << " " << rs.width << "^2: cold " << cold_s << " s, cached " << cached_s
                          << " s (predicted " << predicted.seconds << "), error estimate " << cached.error.rmse
                          << " (noise " << cached.error.noise << ", maps " << cached.error.photon_map << ")";
                if (r.contains("rmse_net"))
                    std::cerr << ", RMSE raw " << r["rmse_raw"].get<double>() << " net " << r["rmse_net"].get<double>();
                if (r.contains("noise_between_seeds"))
                    std::cerr << ", seeds: samples " << r["noise_between_seeds"].get<double>() << " maps "
                              << r["maps_between_seeds"].get<double>();
                std::cerr << "\n";
                doc["frames"].push_back(r);
            }
        }
    }
    doc["load_end"] = pm::bench::load_average();
    if (!out.empty()) std::ofstream(out) << doc.dump(1) << "\n";
    else std::cout << doc.dump(1) << "\n";
    return 0;
}
