#include <photonmap/error.hpp>
#include <photonmap/photon_maps.hpp>
#include <photonmap/progressive.hpp>
#include <photonmap/scene.hpp>

#include "../photons/map_caches.hpp"
#include "../sampling/rng.hpp"
#include "neighbour_edge.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace pm {

PassPlan plan_pass(int pass, const PhotonSettings& first, const RenderSettings& settings, double alpha) {
    PassPlan p;
    p.pass = std::max(1, pass);
    if (p.pass == 1) {
        p.photon_seed = first.seed;
        p.sample_seed = settings.seed;
        return p;
    }
    // Seeds of their own per pass, apart from the first's (which keeps the
    // settings' own, so that pass 1 is exactly render()).
    const std::uint64_t pass_key = std::uint64_t(p.pass) * 0x9E3779B97F4A7C15ull;
    p.photon_seed = detail::mix64(first.seed ^ pass_key);
    p.sample_seed = detail::mix64(settings.seed ^ pass_key ^ 0xD1B54A32D192ED03ull);
    // The disc's area against the first pass's: i^(alpha - 1).
    p.radius_scale = std::pow(double(p.pass), 0.5 * (alpha - 1.0));
    return p;
}

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

void check_options(const ProgressiveOptions& o) {
    if (o.max_passes < 0) throw SettingsError("max_passes", "max_passes must be >= 0");
    if (!(o.time_budget >= 0.0)) throw SettingsError("time_budget", "time_budget must be >= 0 seconds");
    if (!(o.target_error >= 0.0)) throw SettingsError("target_error", "target_error must be >= 0");
    if (!(o.alpha > 0.0 && o.alpha < 1.0)) throw SettingsError("alpha", "alpha must lie in (0, 1)");
    if (o.max_passes == 0 && o.time_budget == 0.0 && o.target_error == 0.0)
        throw SettingsError("max_passes",
                            "progressive rendering needs a stopping rule: max_passes, time_budget or target_error");
}

// The passes' sum per layer (double, so that a thousand passes add exactly
// enough), and the spread of passes 2.. in the combined layer (Welford).
class PassMean {
public:
    void add(const Frame& f, bool spread) {
        if (m_count == 0) {
            m_mean = f; // the first frame's shape, settings, aux layers and error
            for (std::size_t l = 0; l < kLayerCount; ++l)
                if (f.layers[l]) m_sum[l].assign(f.layers[l]->rgb.begin(), f.layers[l]->rgb.end());
        } else {
            for (std::size_t l = 0; l < kLayerCount; ++l) {
                if (!f.layers[l] || m_sum[l].empty()) continue;
                const auto& rgb = f.layers[l]->rgb;
                for (std::size_t i = 0; i < rgb.size(); ++i) m_sum[l][i] += double(rgb[i]);
            }
            m_mean.mean_spp += f.mean_spp;
            m_mean.non_finite_samples += f.non_finite_samples;
            for (const std::string& w : f.warnings)
                if (std::find(m_mean.warnings.begin(), m_mean.warnings.end(), w) == m_mean.warnings.end())
                    m_mean.warnings.push_back(w);
        }
        ++m_count;
        if (spread) add_spread(f.layer(Layer::combined).rgb);
    }

    int count() const { return m_count; }

    // Mean over pixels and channels of the sample variance of passes 2..
    // (each an independent estimate of the same expectation), or -1 with
    // fewer than two of them.
    double pass_variance() const {
        if (m_spread_count < 2 || m_m2.empty()) return -1.0;
        double sum = 0.0;
        for (double v : m_m2) sum += v;
        return sum / (double(m_m2.size()) * double(m_spread_count - 1));
    }

    Frame mean() const {
        Frame f = m_mean;
        const double inv = 1.0 / double(m_count);
        for (std::size_t l = 0; l < kLayerCount; ++l) {
            if (!f.layers[l]) continue;
            auto& rgb = f.layers[l]->rgb;
            for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = float(m_sum[l][i] * inv);
        }
        f.passes = m_count;
        return f;
    }

private:
    void add_spread(const std::vector<float>& rgb) {
        if (m_welford_mean.empty()) {
            m_welford_mean.assign(rgb.size(), 0.0);
            m_m2.assign(rgb.size(), 0.0);
        }
        ++m_spread_count;
        for (std::size_t i = 0; i < rgb.size(); ++i) {
            const double x = double(rgb[i]), d = x - m_welford_mean[i];
            m_welford_mean[i] += d / double(m_spread_count);
            m_m2[i] += d * (x - m_welford_mean[i]);
        }
    }

    Frame m_mean;
    std::array<std::vector<double>, kLayerCount> m_sum;
    std::vector<double> m_welford_mean, m_m2;
    int m_count = 0;
    int m_spread_count = 0;
};

// The adaptive pass's choice for every later pass, from the first pass's
// image by render()'s own edge rule on its first samples. Taken from an
// image the later passes do not sample, it leaves their pixel means unbiased.
std::shared_ptr<const std::vector<std::uint8_t>> refine_mask(const Frame& first, const RenderSettings& settings) {
    if (settings.max_spp <= settings.spp) return nullptr;
    const Image& img = first.layer(Layer::combined);
    const int w = img.width, h = img.height;
    auto mean_at = [&](int x, int y) {
        const std::size_t o = (std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3;
        return (img.rgb[o] + img.rgb[o + 1] + img.rgb[o + 2]) * (1.0f / 3.0f);
    };
    const float target = float(settings.adaptive_error);
    auto mask = std::make_shared<std::vector<std::uint8_t>>(std::size_t(w) * std::size_t(h), 0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            (*mask)[std::size_t(y) * std::size_t(w) + std::size_t(x)] =
                detail::differs_from_neighbours(x, y, w, h, target, mean_at) ? 1 : 0;
    return mask;
}

// What a later pass renders with: its plan's seeds, the first maps' radii
// shrunk, the first pass's adaptive choice, and only estimators whose bias
// shrinks with the radius.
struct PassInputs {
    PhotonSettings photons;
    RenderSettings render;
    RenderOptions options;
    BuildOptions build;
};

PassInputs pass_inputs(const PassPlan& plan, const PhotonMaps& first_maps, const RenderSettings& settings,
                       const ProgressiveOptions& o, std::shared_ptr<const std::vector<std::uint8_t>> mask) {
    const PhotonSettings& first = first_maps.settings();
    PassInputs in;
    in.photons = first;
    in.photons.seed = plan.photon_seed;
    in.photons.global_radius = first.global_radius * plan.radius_scale; // the records' blend
    in.photons.irradiance_stride = 0;
    in.render = settings;
    in.render.seed = plan.sample_seed;
    in.options = o.render;
    in.options.radius_guide = RadiusGuide{&first_maps, plan.radius_scale};
    in.options.progress = nullptr;
    // Gather records, with their spacing shrunk as the disc is (records per
    // disc kept), so that their blend's blur goes as the radius does; they
    // cost less per pass than the per-sample gather's noise does.
    in.options.record_caches = true;
    in.options.approximate_glossy = false;
    in.options.aux_layers = false;
    in.options.target_error = 0.0;
    in.options.time_budget = 0.0;
    in.options.refine_mask = std::move(mask);
    // Many short passes shrink the radii sooner than a few long ones: the
    // passes share the gather's and glossy lobes' samples among themselves.
    in.render.gather_rays = std::max(1, settings.gather_rays / 4);
    in.render.glossy_samples = settings.glossy_samples > 0 ? std::max(1, settings.glossy_samples / 4) : 0;
    // Pass 2's own estimate stands in for the spread until there are two later passes.
    in.options.error_estimate = plan.pass == 2;
    in.build.cancel = o.render.cancel;
    in.build.threads = o.render.threads;
    in.build.caustic_records = false;
    in.build.gather_record_rays = std::max(1, detail::kGatherRecordRays / 4);
    const double records_per_disc = double(detail::kGatherRecordStride) * plan.radius_scale * plan.radius_scale;
    in.build.gather_record_stride = std::size_t(std::max(1.0, std::round(records_per_disc)));
    return in;
}

} // namespace

Frame render_progressive(const Scene& scene, const PhotonMaps& first, const Camera& camera,
                         const RenderSettings& settings, const ProgressiveOptions& options) {
    check_options(options);
    validate(settings);
    const auto t0 = Clock::now();
    RenderOptions first_options = options.render;
    first_options.target_error = 0.0;
    first_options.time_budget = 0.0;
    const Frame first_frame = render(scene, first, camera, settings, first_options);
    PassMean mean;
    mean.add(first_frame, false);
    const auto mask = refine_mask(first_frame, settings);
    const double first_seconds = seconds_since(t0);

    // The mean's photon-map share: pass 1's own, then each later pass's
    // blur shrinks with its disc's area (the model of a pass without caches
    // is taken from pass 2's maps, scaled by i^(alpha - 1)).
    double bias_sum = first_frame.error.photon_map;
    double later_bias = -1.0;
    double noise1_sq = first_frame.error.noise * first_frame.error.noise;
    auto running_error = [&](const Frame& latest) {
        const int n = mean.count();
        ErrorEstimate e;
        const double v = mean.pass_variance();
        // With fewer than two later passes, their spread is each pass's own estimate.
        const double later_var = v >= 0.0 ? v : latest.error.noise * latest.error.noise;
        e.noise = std::sqrt((double(n - 1) * later_var + noise1_sq) / (double(n) * double(n)));
        e.photon_map = bias_sum / double(n);
        e.rmse = std::hypot(e.noise, e.photon_map);
        e.probe_pixels = first_frame.error.probe_pixels;
        return e;
    };

    Frame out = mean.mean();
    out.stopped_by = StopRule::samples;
    PassReport report;
    report.plan = plan_pass(1, first.settings(), settings, options.alpha);
    report.pass_seconds = first_seconds;
    report.elapsed = first_seconds;
    report.error = out.error;
    double last_pass = first_seconds;
    bool go_on = !options.on_pass || options.on_pass(out, report);
    if (!go_on) out.stopped_by = StopRule::caller;
    while (go_on) {
        const double elapsed = seconds_since(t0);
        if (options.target_error > 0.0 && out.error.rmse <= options.target_error) {
            out.stopped_by = StopRule::target_error;
            break;
        }
        if (options.max_passes > 0 && mean.count() >= options.max_passes) {
            out.stopped_by = StopRule::samples;
            break;
        }
        if (options.time_budget > 0.0 && elapsed + last_pass > options.time_budget) {
            out.stopped_by = StopRule::time_budget;
            break;
        }
        const auto tp = Clock::now();
        const PassPlan plan = plan_pass(mean.count() + 1, first.settings(), settings, options.alpha);
        const PassInputs in = pass_inputs(plan, first, settings, options, mask);
        const auto maps = PhotonMaps::build(scene, in.photons, in.build);
        const Frame f = render(scene, *maps, camera, in.render, in.options);
        if (later_bias < 0.0) later_bias = f.error.photon_map / (plan.radius_scale * plan.radius_scale);
        bias_sum += later_bias * plan.radius_scale * plan.radius_scale;
        mean.add(f, true);
        last_pass = seconds_since(tp);
        out = mean.mean();
        out.error = running_error(f);
        report.plan = plan;
        report.pass_seconds = last_pass;
        report.elapsed = seconds_since(t0);
        report.error = out.error;
        if (options.on_pass && !options.on_pass(out, report)) {
            out.stopped_by = StopRule::caller;
            break;
        }
    }
    out.timings = first_frame.timings;
    out.timings.push_back({"progressive passes", seconds_since(t0) - first_seconds});
    return out;
}

} // namespace pm
