// photonmap: render a glTF scene with photon mapping from the command line.
#include "arguments.hpp"
#include "progress_bar.hpp"

#include <photonmap/photonmap.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <iostream>

namespace {

void print_effects(const pm::Effects& fx) {
    auto line = [](const char* name, const pm::EffectDecision& d) {
        std::fprintf(stderr, "  %-12s %-3s  %s\n", name, d.enabled ? "yes" : "no", d.reason.c_str());
    };
    std::fprintf(stderr, "effects:\n");
    line("light", fx.light_reaches_scene);
    line("caustics", fx.caustics);
    line("diffuse", fx.diffuse);
    line("specular", fx.specular);
    line("refraction", fx.refraction);
    line("glossy", fx.glossy);
    line("emission", fx.emission);
}

void print_scene(const pm::Scene& scene) {
    std::fprintf(stderr, "scene: %zu triangles, %zu materials, %zu lights, %zu cameras\n", scene.triangle_count(),
                 scene.materials().size(), scene.lights().size(), scene.cameras().size());
    for (const std::string& w : scene.warnings()) std::fprintf(stderr, "warning: %s\n", w.c_str());
}

int run_info(const pm::cli::InfoCommand& cmd) {
    const auto scene = pm::Scene::load(cmd.scene);
    print_scene(*scene);
    for (const pm::Light& l : scene->lights())
        std::fprintf(stderr, "  light %-28s %-11s power %.4g %.4g %.4g W\n", l.name.c_str(),
                     pm::to_string(l.type).c_str(), l.power.x, l.power.y, l.power.z);
    print_effects(scene->effects());
    return 0;
}

// Every frame of a camera path from one set of maps: the world-space caches
// filled by early frames make later ones cheaper. Writes OUT_0000.exr ...
int render_path(const pm::cli::RenderCommand& cmd, const pm::Scene& scene, const pm::PhotonMaps& maps,
                const pm::ProgressCallback& progress) {
    std::ifstream in(cmd.path, std::ios::binary);
    if (!in) throw pm::SettingsError("--path: cannot read '" + cmd.path + "'");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const pm::CameraPath path = pm::parse_camera_path(text, 100000);
    const std::filesystem::path stem = std::filesystem::path(cmd.scene).stem();
    const std::filesystem::path out = cmd.out_exr.empty() ? stem.string() + ".exr" : cmd.out_exr;
    const auto layer = pm::layer_from_string(cmd.png_layer);
    if (!layer) throw pm::SettingsError("--png-layer: unknown layer '" + cmd.png_layer + "'");
    for (std::size_t i = 0; i < path.poses.size(); ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        const pm::Frame frame = pm::render(scene, maps, pm::path_camera(scene.cameras(), path.poses[i]), cmd.render,
                                           {progress, nullptr, cmd.threads});
        for (const std::string& w : frame.warnings) std::fprintf(stderr, "warning: frame %zu: %s\n", i, w.c_str());
        char suffix[16];
        std::snprintf(suffix, sizeof suffix, "_%04zu", i);
        std::filesystem::path exr = out.parent_path() / (out.stem().string() + suffix + ".exr");
        pm::write_exr(frame, exr);
        if (cmd.write_png) pm::write_png(frame, std::filesystem::path(exr).replace_extension(".png"), *layer);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::printf("frame %zu/%zu  %.3f s  wrote %s\n", i + 1, path.poses.size(), s, exr.string().c_str());
    }
    return 0;
}

int run_render(const pm::cli::RenderCommand& cmd) {
    using Clock = std::chrono::steady_clock;
    const auto t_start = Clock::now();
    pm::PhaseTimings phases;
    auto t0 = Clock::now();
    const auto scene = pm::Scene::load(cmd.scene);
    phases.push_back({"scene load + BVH", std::chrono::duration<double>(Clock::now() - t0).count()});
    if (!cmd.quiet) {
        print_scene(*scene);
        print_effects(scene->effects());
    }
    pm::cli::ProgressBar bar(!cmd.quiet);
    auto progress = [&bar](std::string_view phase, double f) { bar.update(phase, f); };

    const auto maps = pm::PhotonMaps::build(*scene, cmd.photons, {progress, nullptr, cmd.threads});
    const pm::PhotonMapStats& ms = maps->stats();
    for (const std::string& w : ms.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    phases.insert(phases.end(), ms.timings.begin(), ms.timings.end());

    if (!cmd.path.empty()) return render_path(cmd, *scene, *maps, progress);
    const pm::Frame frame =
        pm::render(*scene, *maps, scene->camera(cmd.camera), cmd.render, {progress, nullptr, cmd.threads});
    for (const std::string& w : frame.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    phases.insert(phases.end(), frame.timings.begin(), frame.timings.end());

    const std::filesystem::path stem = std::filesystem::path(cmd.scene).stem();
    const std::string exr = cmd.out_exr.empty() ? stem.string() + ".exr" : cmd.out_exr;
    t0 = Clock::now();
    pm::write_exr(frame, exr);
    std::string png;
    if (cmd.write_png) {
        png = cmd.out_png.empty() ? std::filesystem::path(exr).replace_extension(".png").string() : cmd.out_png;
        const auto layer = pm::layer_from_string(cmd.png_layer);
        if (!layer) throw pm::SettingsError("--png-layer: unknown layer '" + cmd.png_layer + "'");
        pm::write_png(frame, png, *layer);
    }
    phases.push_back({"write images", std::chrono::duration<double>(Clock::now() - t0).count()});
    const double total = std::chrono::duration<double>(Clock::now() - t_start).count();

    std::fprintf(stderr, "photons: global %zu stored of %llu emitted (%s), caustic %zu stored of %llu emitted (%s)\n",
                 ms.global_stored, (unsigned long long)ms.global_emitted, ms.global_reason.c_str(),
                 ms.caustic_stored, (unsigned long long)ms.caustic_emitted, ms.caustic_reason.c_str());
    std::fprintf(stderr, "layers:");
    for (pm::Layer l : pm::kAllLayers)
        std::fprintf(stderr, " %s%s", pm::to_string(l).c_str(), frame.has(l) ? "" : "(absent)");
    std::fprintf(stderr, "\ntimings (s):\n");
    for (const auto& [name, s] : phases) std::fprintf(stderr, "  %-26s %8.3f\n", name.c_str(), s);
    std::fprintf(stderr, "  %-26s %8.3f\n", "total", total);
    std::printf("wrote %s%s%s\n", exr.c_str(), png.empty() ? "" : " and ", png.c_str());

    if (!cmd.reference.empty()) {
        const pm::Image ref = pm::read_exr(cmd.reference);
        const pm::Image& img = frame.layer(pm::Layer::combined);
        std::printf("rmse %.5f  relmse %.5f  (against %s)\n", pm::rmse(img, ref), pm::relative_mse(img, ref),
                    cmd.reference.c_str());
        if (!cmd.regions.empty()) {
            const std::string key = stem.string();
            for (const auto& [name, rect] : pm::read_regions(cmd.regions, key, img.width, img.height)) {
                const glm::dvec3 a = pm::mean_rgb(img, rect), b = pm::mean_rgb(ref, rect);
                std::printf("  %-18s mean %.4f %.4f %.4f  ref %.4f %.4f %.4f  rmse %.4f\n", name.c_str(), a.x, a.y,
                            a.z, b.x, b.y, b.z, pm::rmse(img, ref, rect));
            }
        }
    }
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    try {
        const pm::cli::Command cmd = pm::cli::parse_arguments(argc, argv);
        if (cmd.help) {
            std::cout << pm::cli::usage();
            return 0;
        }
        if (cmd.version) {
            std::cout << "photonmap " << pm::kVersion << "\n";
            return 0;
        }
        if (cmd.info) return run_info(*cmd.info);
        return run_render(*cmd.render);
    } catch (const pm::SceneError& e) {
        std::fprintf(stderr, "scene error: %s\n", e.what());
        return 2;
    } catch (const pm::SettingsError& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 64;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
}
