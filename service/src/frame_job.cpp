#include "frame_job.hpp"

#include <photonmap/error.hpp>
#include <photonmap/image_io.hpp>
#include <photonmap/render.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace pmd {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string layer_list(const pm::Frame& frame) {
    std::string s;
    for (pm::Layer l : pm::kAllLayers) {
        if (!frame.has(l)) continue;
        if (!s.empty()) s += ',';
        s += pm::to_string(l);
    }
    return s;
}

// How strict a stopping rule is, to name the one that ended a banded frame.
int severity(pm::StopRule r) {
    switch (r) {
    case pm::StopRule::samples: return 0;
    case pm::StopRule::target_error: return 1;
    case pm::StopRule::round_limit: return 2;
    case pm::StopRule::error_floor: return 3;
    case pm::StopRule::time_budget: return 4;
    case pm::StopRule::caller: return 5;
    }
    return 0;
}

// Copies the rows of `band` (at `row` of the assembled frame) into `whole`.
void place_band(pm::Frame& whole, const pm::Frame& band, int row) {
    const std::size_t w = std::size_t(whole.width);
    for (std::size_t l = 0; l < pm::kLayerCount; ++l) {
        if (!band.layers[l]) continue;
        if (!whole.layers[l]) whole.layers[l].emplace(whole.width, whole.height);
        std::memcpy(whole.layers[l]->rgb.data() + std::size_t(row) * w * 3, band.layers[l]->rgb.data(),
                    band.layers[l]->rgb.size() * sizeof(float));
    }
    if (band.aux) {
        if (!whole.aux) {
            whole.aux.emplace();
            whole.aux->albedo = pm::Image(whole.width, whole.height);
            whole.aux->normal = pm::Image(whole.width, whole.height);
            whole.aux->depth.assign(std::size_t(whole.width) * std::size_t(whole.height), 0.0f);
        }
        std::memcpy(whole.aux->albedo.rgb.data() + std::size_t(row) * w * 3, band.aux->albedo.rgb.data(),
                    band.aux->albedo.rgb.size() * sizeof(float));
        std::memcpy(whole.aux->normal.rgb.data() + std::size_t(row) * w * 3, band.aux->normal.rgb.data(),
                    band.aux->normal.rgb.size() * sizeof(float));
        std::memcpy(whole.aux->depth.data() + std::size_t(row) * w, band.aux->depth.data(),
                    band.aux->depth.size() * sizeof(float));
    }
    whole.non_finite_samples += band.non_finite_samples;
    for (const auto& [name, s] : band.timings) {
        auto it = std::find_if(whole.timings.begin(), whole.timings.end(), [&](auto& p) { return p.first == name; });
        if (it == whole.timings.end()) whole.timings.push_back({name, s});
        else it->second += s;
    }
}

} // namespace

pm::RenderOptions render_options(const FrameJob& job) {
    pm::RenderOptions options;
    options.aux_layers = job.aux_layers;
    options.cancel = job.cancel.get();
    options.threads = job.threads;
    options.region = job.region;
    options.target_error = job.target_error;
    options.time_budget = job.time_budget;
    // The photons view costs a lookup per sample: only for the requests that show it.
    options.photons_view = job.format == ImageFormat::exr || job.layer == pm::Layer::photons;
    return options;
}

void encode_frame(const FrameJob& job, const pm::Frame& frame, FrameResult& out) {
    out.layers = layer_list(frame);
    out.error = frame.error;
    out.stopped_by = pm::to_string(frame.stopped_by);
    out.rounds = frame.rounds;
    out.mean_spp = frame.mean_spp;
    const auto t0 = Clock::now();
    std::vector<unsigned char> bytes;
    if (job.format == ImageFormat::exr) {
        pm::ExrOptions exr;
        exr.metadata.scene_id = job.scene_id;
        exr.metadata.photons = job.assets->maps->settings();
        exr.metadata.timings = job.assets->maps->stats().timings;
        bytes = pm::encode_exr(frame, exr);
        out.content_type = "image/x-exr";
    } else {
        if (!frame.has(job.layer))
            throw LayerAbsent("layer '" + pm::to_string(job.layer) + "' is not part of this scene's frames (it has " +
                              out.layers + ")");
        bytes = pm::encode_png(frame.layer(job.layer), pm::PngOptions{.exposure = job.exposure, .tone = job.tone});
        out.content_type = "image/png";
    }
    out.bytes.assign(bytes.begin(), bytes.end());
    out.encode_s = seconds_since(t0);
}

FrameResult render_frame(const FrameJob& job) {
    FrameResult out;
    const auto t0 = Clock::now();
    const pm::Frame frame =
        pm::render(*job.assets->scene, *job.assets->maps, job.camera, job.settings, render_options(job));
    out.gather_s = seconds_since(t0);
    encode_frame(job, frame, out);
    return out;
}

void FrameJob::run() {
    try {
        const double queued = seconds_since(enqueued);
        if (cancel->is_cancelled()) throw pm::Cancelled();
        FrameResult r = render_frame(*this);
        r.queue_s = queued;
        promise.set_value(std::move(r));
    } catch (...) {
        promise.set_exception(std::current_exception());
    }
}

void FrameJob::plan_bands() {
    m_planned = true;
    const pm::PixelRegion whole = region ? *region : pm::PixelRegion{0, 0, settings.width, settings.height};
    const int rows = whole.height();
    int band = rows;
    if (predicted_seconds > slice_seconds && slice_seconds > 0.0) {
        band = int(std::ceil(double(rows) * slice_seconds / predicted_seconds));
        band = std::clamp(band + band % 2, 2, rows); // even: the first pass's 2x2 quads stay whole
    }
    for (int y = whole.y0; y < whole.y1; y += band)
        m_bands.push_back({whole.x0, y, whole.x1, std::min(whole.y1, y + band)});
    m_frame.width = whole.width();
    m_frame.height = whole.height();
    m_frame.camera = camera;
    m_frame.settings = settings;
}

double FrameJob::first_slice_seconds() {
    if (!m_planned) plan_bands();
    if (m_bands.empty()) return predicted_seconds;
    return predicted_seconds * double(m_bands.front().height()) / double(std::max(1, m_frame.height));
}

std::pair<double, double> FrameJob::slice() {
    try {
        if (!m_planned) plan_bands();
        if (m_next == 0) m_queue_s = seconds_since(enqueued);
        if (cancel->is_cancelled()) throw pm::Cancelled();
        const pm::PixelRegion band = m_bands[m_next];
        const double total_px = double(m_frame.width) * double(m_frame.height);
        const double band_px = double(band.width()) * double(band.height());
        pm::RenderOptions options = render_options(*this);
        options.region = band;
        if (time_budget > 0.0) {
            // What is left of the budget, shared among the bands left by their pixels.
            double left_px = 0.0;
            for (std::size_t i = m_next; i < m_bands.size(); ++i)
                left_px += double(m_bands[i].width()) * double(m_bands[i].height());
            options.time_budget = std::max(1e-3, (time_budget - m_render_s) * band_px / std::max(1.0, left_px));
        }
        const auto t0 = Clock::now();
        const pm::Frame part = pm::render(*assets->scene, *assets->maps, camera, settings, options);
        m_render_s += seconds_since(t0);
        place_band(m_frame, part, band.y0 - m_bands.front().y0);
        const double weight = band_px / std::max(1.0, total_px);
        m_noise2 += part.error.noise * part.error.noise * weight;
        m_map2 += part.error.photon_map * part.error.photon_map * weight;
        m_spp += part.mean_spp * weight;
        m_probes += part.error.probe_pixels;
        m_rounds = std::max(m_rounds, part.rounds);
        if (severity(part.stopped_by) > severity(m_stop)) m_stop = part.stopped_by;
        ++m_next;
        const double per_row = predicted_seconds / std::max(1, m_frame.height);
        if (m_next < m_bands.size()) {
            double remaining = 0.0;
            for (std::size_t i = m_next; i < m_bands.size(); ++i) remaining += per_row * m_bands[i].height();
            return {per_row * m_bands[m_next].height(), remaining};
        }
        m_frame.mean_spp = m_spp;
        m_frame.error.noise = std::sqrt(m_noise2);
        m_frame.error.photon_map = std::sqrt(m_map2);
        m_frame.error.rmse = std::hypot(m_frame.error.noise, m_frame.error.photon_map);
        m_frame.error.probe_pixels = m_probes;
        m_frame.rounds = m_rounds;
        m_frame.stopped_by = m_stop;
        if (m_frame.non_finite_samples > 0)
            m_frame.warnings.push_back(std::to_string(m_frame.non_finite_samples) +
                                       " non-finite samples dropped (each pixel averages its finite samples)");
        FrameResult r;
        r.gather_s = m_render_s;
        r.queue_s = m_queue_s;
        r.slices = int(m_bands.size());
        encode_frame(*this, m_frame, r);
        promise.set_value(std::move(r));
    } catch (...) {
        promise.set_exception(std::current_exception());
    }
    return {-1.0, 0.0};
}

} // namespace pmd
