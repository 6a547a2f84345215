#include "frame_job.hpp"

#include <photonmap/error.hpp>
#include <photonmap/image_io.hpp>
#include <photonmap/render.hpp>

namespace pmd {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

} // namespace

FrameResult render_frame(const FrameJob& job) {
    FrameResult out;
    pm::RenderOptions options;
    options.aux_layers = job.aux_layers;
    options.cancel = job.cancel.get();
    options.threads = job.threads;
    options.region = job.region;
    // The photons view costs a lookup per sample: only for the requests that show it.
    options.photons_view = job.format == ImageFormat::exr || job.layer == pm::Layer::photons;

    auto t0 = Clock::now();
    const pm::Frame frame = pm::render(*job.assets->scene, *job.assets->maps, job.camera, job.settings, options);
    out.gather_s = seconds_since(t0);
    for (pm::Layer l : pm::kAllLayers) {
        if (!frame.has(l)) continue;
        if (!out.layers.empty()) out.layers += ',';
        out.layers += pm::to_string(l);
    }

    t0 = Clock::now();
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

} // namespace pmd
