// photonmap: render a glTF scene with photon mapping from the command line.
#include "arguments.hpp"
#include "interrupt.hpp"
#include "output_paths.hpp"
#include "progress_bar.hpp"
#include "scene_report.hpp"

#include <photonmap/photonmap.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <iostream>

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

int run_info(const pm::cli::InfoCommand& cmd) {
    const auto scene = pm::Scene::load(cmd.scene, cmd.load);
    pm::cli::print_scene(*scene);
    pm::cli::print_lights(*scene);
    pm::cli::print_materials(*scene);
    pm::cli::print_textures(*scene);
    pm::cli::print_effects(scene->effects());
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
                                           {progress, &pm::cli::interrupt_token(), cmd.threads});
        if (!cmd.quiet)
            for (const std::string& w : frame.warnings) std::fprintf(stderr, "warning: frame %zu: %s\n", i, w.c_str());
        char suffix[16];
        std::snprintf(suffix, sizeof suffix, "_%04zu", i);
        std::filesystem::path exr = out.parent_path() / (out.stem().string() + suffix + ".exr");
        pm::write_exr(frame, exr);
        if (cmd.write_png) pm::write_png(frame, std::filesystem::path(exr).replace_extension(".png"), *layer);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!cmd.quiet)
            std::printf("frame %zu/%zu  %.3f s  wrote %s\n", i + 1, path.poses.size(), s, exr.string().c_str());
    }
    return 0;
}

pm::Camera pick_camera(const pm::Scene& scene, const pm::cli::RenderCommand& cmd) {
    const pm::cli::CameraOverride& look = cmd.look;
    if (look.eye) return pm::Camera::look_at(*look.eye, *look.target, look.up.value_or(glm::vec3(0, 1, 0)),
                                             look.yfov.value_or(0.8f));
    pm::Camera c = scene.camera(cmd.camera);
    if (look.yfov) c.yfov = *look.yfov;
    return c;
}

void print_summary(const pm::PhotonMapStats& ms, const pm::Frame& frame, const pm::PhaseTimings& phases,
                   double total) {
    std::fprintf(stderr, "photons: global %zu stored of %llu emitted (%s), caustic %zu stored of %llu emitted (%s)\n",
                 ms.global_stored, (unsigned long long)ms.global_emitted, ms.global_reason.c_str(),
                 ms.caustic_stored, (unsigned long long)ms.caustic_emitted, ms.caustic_reason.c_str());
    std::fprintf(stderr, "layers:");
    for (pm::Layer l : pm::kAllLayers)
        std::fprintf(stderr, " %s%s", pm::to_string(l).c_str(), frame.has(l) ? "" : "(absent)");
    if (frame.aux) std::fprintf(stderr, " albedo normal depth");
    std::fprintf(stderr, "\ntimings (s):\n");
    for (const auto& [name, s] : phases) std::fprintf(stderr, "  %-26s %8.3f\n", name.c_str(), s);
    std::fprintf(stderr, "  %-26s %8.3f\n", "total", total);
}

void print_estimate(const pm::CostEstimate& e, const pm::WorkProfile& w, FILE* out) {
    const pm::CostBounds b = pm::cost_bounds();
    std::fprintf(out, "estimate: build %.2f s (x%.2g), peak %.1f MB (x%.2g), maps %.1f MB; "
                      "frame %.2f s cached, %.2f s cold (x%.2g), %.1f samples/pixel, RMSE %.4f (x%.2g)\n",
                 e.build.seconds, b.build_seconds, double(e.build.peak_bytes) / 1e6, b.build_bytes,
                 double(e.build.map_bytes) / 1e6, e.frame.seconds, e.frame.cold_seconds, b.frame_seconds,
                 e.frame.samples_per_pixel, e.frame.rmse, b.rmse);
    std::fprintf(out, "  from: %zu triangles, %zu lights, stored per emitted photon global %.3f caustic %.4f "
                      "(pilot %.3f s)\n",
                 w.triangles, w.lights, w.global_stored_per_emitted, w.caustic_stored_per_emitted, w.pilot_seconds);
}

void print_error(const pm::Frame& frame, FILE* out) {
    std::fprintf(out, "error estimate: rmse %.5f (noise %.5f, photon maps %.5f; %llu probe pixels), %d round%s, ",
                 frame.error.rmse, frame.error.noise, frame.error.photon_map,
                 (unsigned long long)frame.error.probe_pixels, frame.rounds, frame.rounds == 1 ? "" : "s");
    if (frame.passes > 1) std::fprintf(out, "%d passes, ", frame.passes);
    std::fprintf(out, "stopped by %s\n", pm::to_string(frame.stopped_by));
}

void print_comparison(const pm::cli::RenderCommand& cmd, const pm::Frame& frame) {
    const pm::Image ref = pm::read_exr(cmd.reference);
    const pm::Image& img = frame.layer(pm::Layer::combined);
    std::printf("rmse %.5f  relmse %.5f  (against %s)\n", pm::rmse(img, ref), pm::relative_mse(img, ref),
                cmd.reference.c_str());
    if (cmd.regions.empty()) return;
    const std::string key = std::filesystem::path(cmd.scene).stem().string();
    for (const auto& [name, rect] : pm::read_regions(cmd.regions, key, img.width, img.height)) {
        const glm::dvec3 a = pm::mean_rgb(img, rect), b = pm::mean_rgb(ref, rect);
        std::printf("  %-18s mean %.4f %.4f %.4f  ref %.4f %.4f %.4f  rmse %.4f\n", name.c_str(), a.x, a.y, a.z,
                    b.x, b.y, b.z, pm::rmse(img, ref, rect));
    }
}

// --quality converge: progressive passes after the first frame, a line each.
pm::Frame render_converged(const pm::cli::RenderCommand& cmd, const pm::Scene& scene, const pm::PhotonMaps& maps,
                           const pm::Camera& camera, const pm::RenderOptions& ro) {
    pm::ProgressiveOptions po;
    po.render = ro;
    po.render.target_error = po.render.time_budget = 0.0;
    po.max_passes = cmd.passes;
    po.time_budget = cmd.time_budget;
    po.target_error = cmd.target_error;
    if (po.max_passes == 0 && po.time_budget == 0.0 && po.target_error == 0.0) {
        po.time_budget = 120.0;
        if (!cmd.quiet) std::fprintf(stderr, "converge: no --time-budget, --target-error or --passes: 120 s\n");
    }
    if (!cmd.quiet)
        po.on_pass = [](const pm::Frame& f, const pm::PassReport& r) {
            std::fprintf(stderr, "\rpass %d  %.1f s  estimated rmse %.5f (noise %.5f, photon maps %.5f)  radius x%.3f\n",
                         f.passes, r.elapsed, r.error.rmse, r.error.noise, r.error.photon_map, r.plan.radius_scale);
            return true;
        };
    return pm::render_progressive(scene, maps, camera, cmd.render, po);
}

int run_render(const pm::cli::RenderCommand& cmd) {
    const auto t_start = Clock::now();
    const pm::CancelToken& cancel = pm::cli::interrupt_token();

    // Everything that can be refused is refused before minutes of work.
    const std::filesystem::path stem = std::filesystem::path(cmd.scene).stem();
    const std::string exr = cmd.out_exr.empty() ? stem.string() + ".exr" : cmd.out_exr;
    const std::string png = !cmd.write_png ? std::string()
                            : cmd.out_png.empty() ? std::filesystem::path(exr).replace_extension(".png").string()
                                                  : cmd.out_png;
    pm::cli::check_writable("--out", exr);
    if (!png.empty()) pm::cli::check_writable("--png", png);
    const pm::Layer png_layer = *pm::layer_from_string(cmd.png_layer); // checked by the parser

    pm::PhaseTimings phases;
    auto t0 = Clock::now();
    const auto scene = pm::Scene::load(cmd.scene, cmd.load);
    phases.push_back({"scene load + BVH", seconds_since(t0)});
    const pm::Camera camera = pick_camera(*scene, cmd);
    if (!cmd.quiet && !cmd.estimate_only) {
        pm::cli::print_scene(*scene);
        pm::cli::print_effects(scene->effects());
    }
    const pm::WorkProfile work = pm::profile_work(*scene, cmd.photons);
    const pm::CostEstimate predicted{pm::estimate_build(work, cmd.photons, cmd.threads),
                                     pm::estimate_frame(work, cmd.photons, cmd.render, cmd.threads)};
    if (cmd.estimate_only) {
        print_estimate(predicted, work, stdout);
        return 0;
    }
    if (!cmd.quiet) print_estimate(predicted, work, stderr);
    pm::cli::ProgressBar bar(!cmd.quiet);
    auto progress = [&bar](std::string_view phase, double f) { bar.update(phase, f); };

    const auto maps = pm::PhotonMaps::build(*scene, cmd.photons, {progress, &cancel, cmd.threads});
    const pm::PhotonMapStats& ms = maps->stats();
    phases.insert(phases.end(), ms.timings.begin(), ms.timings.end());
    if (!cmd.path.empty()) return render_path(cmd, *scene, *maps, progress);
    pm::RenderOptions ro{progress, &cancel, cmd.threads};
    ro.aux_layers = cmd.aux;
    ro.target_error = cmd.target_error;
    ro.time_budget = cmd.time_budget;
    if (!png.empty()) {
        const auto planned = pm::planned_layers(*scene, *maps, ro);
        if (std::find(planned.begin(), planned.end(), png_layer) == planned.end())
            throw pm::SettingsError("--png-layer " + cmd.png_layer +
                                    ": the scene does not call for this layer (photonmap info shows its effects)");
    }

    const pm::Frame frame = cmd.progressive ? render_converged(cmd, *scene, *maps, camera, ro)
                                            : pm::render(*scene, *maps, camera, cmd.render, ro);
    phases.insert(phases.end(), frame.timings.begin(), frame.timings.end());

    t0 = Clock::now();
    pm::cli::PendingOutputs outputs;
    pm::ExrOptions exr_options = cmd.exr;
    exr_options.metadata.photons = cmd.photons;
    exr_options.metadata.scene_id = stem.string();
    exr_options.metadata.timings = {phases.front()};
    exr_options.metadata.timings.insert(exr_options.metadata.timings.end(), ms.timings.begin(), ms.timings.end());
    pm::write_exr(frame, outputs.temporary_for(exr), exr_options);
    if (!png.empty()) pm::write_png(frame, outputs.temporary_for(png), png_layer, cmd.png);
    if (cancel.is_cancelled()) throw pm::Cancelled(); // the temporaries go, nothing is replaced
    outputs.commit();
    phases.push_back({"write images", seconds_since(t0)});

    if (!cmd.quiet) {
        for (const std::string& w : ms.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
        for (const std::string& w : frame.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
        print_summary(ms, frame, phases, seconds_since(t_start));
        print_error(frame, stderr);
        std::printf("wrote %s%s%s\n", exr.c_str(), png.empty() ? "" : " and ", png.c_str());
    }
    if (!cmd.reference.empty()) print_comparison(cmd, frame);
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    try {
        const pm::cli::Command cmd = pm::cli::parse_arguments(argc, argv);
        if (!cmd.help.empty()) {
            std::cout << cmd.help;
            return 0;
        }
        if (cmd.version) {
            std::cout << "photonmap " << pm::kVersion << "\n";
            return 0;
        }
        if (cmd.info) return run_info(*cmd.info);
        return run_render(*cmd.render);
    } catch (const pm::Cancelled&) {
        std::fprintf(stderr, "\ninterrupted: nothing written\n");
        return 130;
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
