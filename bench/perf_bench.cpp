// The performance benchmark (docs/performance.md), one command:
//   perf_bench --scene S.gltf --reference R.exr [--size 512] [--quality default]
//              [--orbit 24] [--json out.json]
// It measures, in one run and one process:
//   cold      scene load + photon maps + first frame (empty caches)
//   cached    the same pose again (maps and world-space caches warm), RMSE
//   orbit     a camera arc from fresh maps: frame 1 fills the caches, frames
//             2..N reuse them; median(frame k) / frame 1
//   identity  an orbit pose after the orbit == the same pose from fresh maps, bit for bit
//   noise     RMSE between two pixel seeds of one pose (combined and indirect layer)
//   embree    rays through the renderer's wrapper vs raw rtcIntersect1/rtcOccluded1
//   flann     the renderer's k-NN vs a bare FLANN findNeighbors loop, same map and k
//   threads   1 -> 2 threads for photon tracing and for rendering (wall; CPU too)
//   memory    bytes per stored photon, kd-trees and caches included
// Wall times depend on the machine's load: the report prints `uptime` and
// CPU seconds beside every wall figure.
#include "../libphotonmap/src/photons/map_caches.hpp"
#include "../libphotonmap/src/geometry/embree_scene.hpp"
#include "../libphotonmap/src/geometry/ray_offset.hpp"
#include "../libphotonmap/src/photons/photon_maps_data.hpp"
#include "../libphotonmap/src/photons/radiance_estimate.hpp"
#include "../libphotonmap/src/render/camera_rays.hpp"
#include "../libphotonmap/src/scene/light_sampling.hpp"
#include "../libphotonmap/src/scene/scene_data.hpp"
#include "../libphotonmap/src/scene/make_surface.hpp"
#include "../libphotonmap/src/sampling/rng.hpp"

#include "bench_args.hpp"
#include "process_stats.hpp"

#include <photonmap/photonmap.hpp>

#include <embree3/rtcore.h>
#include <flann/algorithms/dist.h>
#include <flann/algorithms/kdtree_single_index.h>
#include <flann/util/matrix.h>
#include <flann/util/result_set.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

struct Timed {
    double wall = 0.0, cpu = 0.0;
};

template <class F>
Timed timed(F&& f) {
    const auto t0 = Clock::now();
    const double c0 = pm::bench::cpu_seconds();
    f();
    return {std::chrono::duration<double>(Clock::now() - t0).count(), pm::bench::cpu_seconds() - c0};
}

std::string uptime() {
    std::ifstream in("/proc/loadavg");
    std::string a, b, c;
    in >> a >> b >> c;
    return a + " " + b + " " + c;
}

// Flat JSON writer: keys in insertion order, numbers and strings only.
struct Report {
    std::vector<std::pair<std::string, std::string>> items;
    void num(const std::string& k, double v) {
        std::ostringstream s;
        s.precision(6);
        s << v;
        items.emplace_back(k, s.str());
        std::printf("  %-34s %s\n", k.c_str(), s.str().c_str());
    }
    void str(const std::string& k, const std::string& v) {
        items.emplace_back(k, "\"" + v + "\"");
        std::printf("  %-34s %s\n", k.c_str(), v.c_str());
    }
    void timed(const std::string& k, const Timed& t) {
        num(k + "_wall_s", t.wall);
        num(k + "_cpu_s", t.cpu);
    }
    std::string json() const {
        std::string out = "{\n";
        for (std::size_t i = 0; i < items.size(); ++i)
            out += "  \"" + items[i].first + "\": " + items[i].second + (i + 1 < items.size() ? ",\n" : "\n");
        return out + "}\n";
    }
};

bool same_bits(const pm::Frame& a, const pm::Frame& b) {
    const pm::Image& x = a.layer(pm::Layer::combined);
    const pm::Image& y = b.layer(pm::Layer::combined);
    return x.rgb.size() == y.rgb.size() && std::memcmp(x.rgb.data(), y.rgb.data(), x.rgb.size() * sizeof(float)) == 0;
}

// An arc of `n` poses around the point the scene camera looks at (at the
// distance of its first hit), turning about `up` by +-half_angle.
std::vector<pm::Camera> orbit(const pm::Scene& scene, const pm::Camera& c, int n, float half_angle) {
    const auto& sd = scene.data();
    const pm::detail::Hit hit = sd.bvh->intersect({c.eye, c.forward});
    const float d = hit.valid() ? hit.t * 0.5f : 1.0f;
    const glm::vec3 target = c.eye + d * c.forward;
    std::vector<pm::Camera> out;
    for (int i = 0; i < n; ++i) {
        const float a = n > 1 ? -half_angle + 2.0f * half_angle * float(i) / float(n - 1) : 0.0f;
        const glm::vec3 off = c.eye - target;
        const glm::vec3 u = c.up;
        // Rodrigues rotation of the offset about up.
        const glm::vec3 r = off * std::cos(a) + glm::cross(u, off) * std::sin(a) + u * glm::dot(u, off) * (1.0f - std::cos(a));
        out.push_back(pm::Camera::look_at(target + r, target, c.up, c.yfov));
    }
    return out;
}

struct RayBatch {
    std::vector<pm::detail::Ray> camera;
    std::vector<pm::detail::Ray> shadow; // tmax set to the light sample's distance
    std::vector<glm::vec3> diffuse_hits; // k-NN query points
    std::vector<glm::vec3> diffuse_normals;
};

RayBatch make_rays(const pm::Scene& scene, const pm::Camera& cam, int w, int h) {
    using namespace pm::detail;
    const SceneData& sd = scene.data();
    const CameraRays rays(cam, w, h);
    RayBatch b;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const Ray r = rays.ray(x + 0.5f, y + 0.5f);
            b.camera.push_back(r);
            const Hit hit = sd.bvh->intersect(r);
            if (!hit.valid()) continue;
            const Surface s = make_surface(sd, r, hit);
            if (!s.material->is_diffuse() || sd.lights.empty()) continue;
            b.diffuse_hits.push_back(s.p);
            b.diffuse_normals.push_back(s.ng_facing());
            Rng rng(1, RngDomain::tests, std::uint64_t(y) * w + x);
            const DirectSample ds = sample_direct(sd, 0, s.p, {rng.uniform(), rng.uniform(), rng.uniform()});
            if (!std::isfinite(ds.distance)) continue;
            b.shadow.push_back({offset_ray_origin(s.p, s.ng_facing()), ds.wi, ds.distance * (1.0f - 1e-4f)});
        }
    return b;
}

// A raw Embree scene over the same meshes with the same flags as EmbreeScene.
struct RawEmbree {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    explicit RawEmbree(const std::vector<pm::detail::TriangleMesh>& meshes) {
        device = rtcNewDevice("verbose=0");
        scene = rtcNewScene(device);
        rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
        rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
        for (std::size_t i = 0; i < meshes.size(); ++i) {
            RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
            rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, meshes[i].positions.data(), 0,
                                       sizeof(glm::vec3), meshes[i].vertex_count());
            rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, meshes[i].indices.data(), 0,
                                       3 * sizeof(std::uint32_t), meshes[i].triangle_count());
            rtcCommitGeometry(g);
            rtcAttachGeometryByID(scene, g, unsigned(i));
            rtcReleaseGeometry(g);
        }
        rtcCommitScene(scene);
    }
    ~RawEmbree() {
        rtcReleaseScene(scene);
        rtcReleaseDevice(device);
    }
};

// Best of `reps` single-thread timings (the least disturbed by other load).
template <class F>
double best_of(int reps, F&& f) {
    double best = 1e300;
    for (int i = 0; i < reps; ++i) best = std::min(best, timed(f).cpu);
    return best;
}

volatile std::uint64_t g_sink = 0;

void bench_embree(const pm::Scene& scene, const RayBatch& b, Report& rep) {
    using namespace pm::detail;
    const SceneData& sd = scene.data();
    enable_flush_to_zero();
    RawEmbree raw(sd.meshes);
    const int reps = 5;
    const double raw_i = best_of(reps, [&] {
        std::uint64_t hits = 0;
        for (const Ray& r : b.camera) {
            RTCIntersectContext ctx;
            rtcInitIntersectContext(&ctx);
            RTCRayHit rh;
            rh.ray.org_x = r.origin.x, rh.ray.org_y = r.origin.y, rh.ray.org_z = r.origin.z;
            rh.ray.dir_x = r.dir.x, rh.ray.dir_y = r.dir.y, rh.ray.dir_z = r.dir.z;
            rh.ray.tnear = 0.0f, rh.ray.tfar = r.tmax, rh.ray.time = 0.0f, rh.ray.mask = ~0u, rh.ray.id = 0,
            rh.ray.flags = 0;
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(raw.scene, &ctx, &rh);
            hits += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
        }
        g_sink = g_sink + hits;
    });
    const double ours_i = best_of(reps, [&] {
        std::uint64_t hits = 0;
        for (const Ray& r : b.camera) {
            const Hit h = sd.bvh->intersect(r);
            if (!h.valid()) continue;
            const Surface s = make_surface(sd, r, h); // what the renderer does with every hit
            hits += s.material != nullptr;
        }
        g_sink = g_sink + hits;
    });
    const double raw_o = best_of(reps, [&] {
        std::uint64_t blocked = 0;
        for (const Ray& r : b.shadow) {
            RTCIntersectContext ctx;
            rtcInitIntersectContext(&ctx);
            RTCRay ray;
            ray.org_x = r.origin.x, ray.org_y = r.origin.y, ray.org_z = r.origin.z;
            ray.dir_x = r.dir.x, ray.dir_y = r.dir.y, ray.dir_z = r.dir.z;
            ray.tnear = 0.0f, ray.tfar = r.tmax, ray.time = 0.0f, ray.mask = ~0u, ray.id = 0, ray.flags = 0;
            rtcOccluded1(raw.scene, &ctx, &ray);
            blocked += ray.tfar < 0.0f;
        }
        g_sink = g_sink + blocked;
    });
    const double ours_o = best_of(reps, [&] {
        std::uint64_t blocked = 0;
        for (const Ray& r : b.shadow) blocked += sd.bvh->occluded(r.origin, r.dir, r.tmax);
        g_sink = g_sink + blocked;
    });
    rep.num("embree_camera_rays", double(b.camera.size()));
    rep.num("embree_raw_intersect_mrays_per_s", b.camera.size() / raw_i * 1e-6);
    rep.num("embree_renderer_intersect_mrays_per_s", b.camera.size() / ours_i * 1e-6);
    rep.num("embree_intersect_ratio", raw_i / ours_i);
    rep.num("embree_shadow_rays", double(b.shadow.size()));
    rep.num("embree_raw_occluded_mrays_per_s", b.shadow.size() / raw_o * 1e-6);
    rep.num("embree_renderer_occluded_mrays_per_s", b.shadow.size() / ours_o * 1e-6);
    rep.num("embree_occluded_ratio", raw_o / ours_o);
}

// Bare FLANN: the same tree type and parameters as KdTree, FLANN's own
// KNNResultSet, nothing else.
void bench_flann(const pm::PhotonMaps& maps, const RayBatch& b, const pm::RenderSettings& rs, float diagonal,
                 Report& rep) {
    using namespace pm::detail;
    const PhotonMapsData& md = maps.data();
    if (!md.has_caustic() || b.diffuse_hits.empty()) return;
    std::vector<float> coords(md.caustic.size() * 3);
    for (std::size_t i = 0; i < md.caustic.size(); ++i)
        for (int c = 0; c < 3; ++c) coords[3 * i + c] = md.caustic.position(std::uint32_t(i))[c];
    using Tree = flann::KDTreeSingleIndex<flann::L2_Simple<float>>;
    Tree tree(flann::Matrix<float>(coords.data(), md.caustic.size(), 3),
              flann::KDTreeSingleIndexParams(KdTree::kLeafSize, true));
    tree.buildIndex();
    const std::size_t n = std::min<std::size_t>(b.diffuse_hits.size(), 20000);
    const float r = float(rs.caustic_radius) * diagonal;
    const flann::SearchParams params(flann::FLANN_CHECKS_UNLIMITED, 0.0f, false);
    for (std::size_t k : {std::size_t(rs.caustic_k), kCausticRecordBlend + 1}) {
        const std::string tag = "flann_k" + std::to_string(k);
        std::vector<std::size_t> idx(k);
        std::vector<float> dist(k);
        const double bare = best_of(3, [&] {
            std::uint64_t found = 0;
            for (std::size_t i = 0; i < n; ++i) {
                flann::KNNRadiusResultSet<float> rs2(r * r, k);
                tree.findNeighbors(rs2, &b.diffuse_hits[i].x, params);
                found += rs2.size();
            }
            g_sink = g_sink + found;
        });
        std::vector<Neighbor> out;
        const double ours = best_of(3, [&] {
            std::uint64_t found = 0;
            for (std::size_t i = 0; i < n; ++i) {
                md.caustic.tree().knn(b.diffuse_hits[i], k, r * r, out, false);
                found += out.size();
            }
            g_sink = g_sink + found;
        });
        rep.num(tag + "_queries", double(n));
        rep.num(tag + "_bare_us_per_query", bare / n * 1e6);
        rep.num(tag + "_renderer_us_per_query", ours / n * 1e6);
        rep.num(tag + "_ratio", bare / ours);
    }
    // The full per-sample caustic estimate (k-NN + filter) and the cached blend.
    const double est = best_of(3, [&] {
        glm::vec3 sum(0.0f);
        for (std::size_t i = 0; i < n; ++i)
            sum += estimate_irradiance(md.caustic,
                                       {b.diffuse_hits[i], b.diffuse_normals[i], std::size_t(rs.caustic_k), r,
                                        EstimateFilter::cone});
        g_sink = g_sink + std::uint64_t(sum.x > 0);
    });
    rep.num("caustic_estimate_us_per_sample", est / n * 1e6);
}

struct Options {
    std::string scene_path, ref_path, json_path, quality = "default";
    int size = 512, orbit_frames = 24, spp = 0, area_samples = 0, max_spp = -1;
    double adaptive_error = 0.0;
    bool quick = false; // cold, cached and noise only
};

// nullopt after printing why: the caller exits 2.
std::optional<Options> parse_args(int argc, char** argv) {
    Options o;
    pm::bench::ArgList args(argc, argv);
    while (args.next()) {
        if (args.is("--scene")) o.scene_path = args.value();
        else if (args.is("--reference")) o.ref_path = args.value();
        else if (args.is("--json")) o.json_path = args.value();
        else if (args.is("--quality")) o.quality = args.value();
        else if (args.is("--size")) o.size = args.int_value();
        else if (args.is("--orbit")) o.orbit_frames = std::max(2, args.int_value());
        else if (args.is("--spp")) o.spp = args.int_value(); // override the preset (tuning)
        else if (args.is("--area-samples")) o.area_samples = args.int_value();
        else if (args.is("--max-spp")) o.max_spp = args.int_value();
        else if (args.is("--adaptive-error")) o.adaptive_error = args.double_value();
        else if (args.is("--quick")) o.quick = true;
        else {
            std::cerr << "usage: perf_bench --scene S.gltf [--reference R.exr] [--size N] [--quality Q] "
                         "[--orbit N] [--json out.json]\n";
            return std::nullopt;
        }
    }
    if (o.scene_path.empty()) {
        std::cerr << "perf_bench: --scene is required\n";
        return std::nullopt;
    }
    return o;
}

// What every measurement renders with: the preset, then the overrides.
struct Setup {
    pm::PhotonSettings ps;
    pm::RenderSettings rs;
    pm::RenderOptions ro;
    std::optional<pm::Image> ref; // the reference at the benchmark's size
};

Setup make_setup(const Options& o, Report& rep) {
    Setup s;
    pm::apply_quality(o.quality, s.ps, s.rs);
    s.rs.width = s.rs.height = o.size;
    if (o.spp > 0) s.rs.spp = o.spp;
    if (o.area_samples > 0) s.rs.area_samples = o.area_samples;
    if (o.max_spp >= 0) s.rs.max_spp = o.max_spp;
    if (o.adaptive_error > 0.0) s.rs.adaptive_error = o.adaptive_error;
    rep.num("spp", s.rs.spp);
    rep.num("max_spp", s.rs.max_spp);
    rep.num("adaptive_error", s.rs.adaptive_error);
    s.ro.photons_view = false; // what a PNG request of the combined image asks for
    if (!o.ref_path.empty()) {
        s.ref = pm::read_exr(o.ref_path);
        if (s.ref->width != o.size) s.ref = pm::downsample(*s.ref, s.ref->width / o.size);
    }
    return s;
}

// The scene and maps of the cold run, which the later measurements reuse.
struct Loaded {
    std::shared_ptr<const pm::Scene> scene;
    std::shared_ptr<const pm::PhotonMaps> maps;
    pm::Frame cold_frame;
    float diagonal = 0.0f;
};

// Cold: load + maps + first frame.
Loaded bench_cold(const std::string& scene_path, const Setup& s, Report& rep) {
    Loaded l;
    Timed load, build, first;
    const Timed cold = timed([&] {
        load = timed([&] { l.scene = pm::Scene::load(scene_path); });
        build = timed([&] { l.maps = pm::PhotonMaps::build(*l.scene, s.ps); });
        first = timed([&] { l.cold_frame = pm::render(*l.scene, *l.maps, l.scene->camera(), s.rs, s.ro); });
    });
    l.diagonal = std::max(l.scene->data().bounds.diagonal(), 1e-30f);
    rep.timed("cold_total", cold);
    rep.timed("cold_load", load);
    rep.timed("cold_maps", build);
    rep.timed("cold_first_frame", first);
    return l;
}

// The same pose again with warm maps and caches (and, unless quick, with the
// record caches off); returns the cached frame.
pm::Frame bench_cached(const Loaded& l, const Setup& s, bool quick, Report& rep) {
    pm::Frame cached_frame;
    const Timed cached = timed([&] { cached_frame = pm::render(*l.scene, *l.maps, l.scene->camera(), s.rs, s.ro); });
    rep.timed("cached_frame", cached);
    rep.num("cached_mean_spp", cached_frame.mean_spp);
    rep.num("cached_equals_cold_bitwise", same_bits(l.cold_frame, cached_frame));
    if (s.ref) rep.num("cached_rmse", pm::rmse(cached_frame.layer(pm::Layer::combined), *s.ref));
    if (!quick) {
        pm::RenderOptions nocache = s.ro;
        nocache.record_caches = false;
        pm::Frame plain;
        const Timed uncached = timed([&] { plain = pm::render(*l.scene, *l.maps, l.scene->camera(), s.rs, nocache); });
        rep.timed("no_cache_frame", uncached);
        if (s.ref) rep.num("no_cache_rmse", pm::rmse(plain.layer(pm::Layer::combined), *s.ref));
    }
    return cached_frame;
}

// Noise between two pixel seeds of one pose; the cached layers do not
// change with the seed (no flicker from the caches).
void bench_seed_noise(const Loaded& l, const Setup& s, const pm::Frame& cached_frame, Report& rep) {
    pm::RenderSettings rs2 = s.rs;
    rs2.seed = s.rs.seed + 1;
    const pm::Frame other = pm::render(*l.scene, *l.maps, l.scene->camera(), rs2, s.ro);
    for (pm::Layer layer : pm::kAllLayers)
        if (other.has(layer) && cached_frame.has(layer))
            rep.num("seed_noise_rmse_" + pm::to_string(layer), pm::rmse(other.layer(layer), cached_frame.layer(layer)));
}

// Orbit from fresh maps: frame 1 fills the caches; then one pose after the
// orbit (warm) against the same pose from brand-new maps, bit for bit.
void bench_orbit(const Loaded& l, const Setup& s, int orbit_frames, Report& rep) {
    const pm::Scene& scene = *l.scene;
    const auto poses = orbit(scene, scene.camera(), orbit_frames, 0.35f);
    auto fresh = pm::PhotonMaps::build(scene, s.ps);
    std::vector<double> wall, cpu;
    for (const pm::Camera& c : poses) {
        const Timed t = timed([&] { (void)pm::render(scene, *fresh, c, s.rs, s.ro); });
        wall.push_back(t.wall);
        cpu.push_back(t.cpu);
    }
    auto median = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        return v[v.size() / 2];
    };
    const std::vector<double> rest_w(wall.begin() + 1, wall.end()), rest_c(cpu.begin() + 1, cpu.end());
    rep.num("orbit_frames", orbit_frames);
    rep.num("orbit_frame1_wall_s", wall[0]);
    rep.num("orbit_frame1_cpu_s", cpu[0]);
    rep.num("orbit_framek_median_wall_s", median(rest_w));
    rep.num("orbit_framek_median_cpu_s", median(rest_c));
    rep.num("orbit_ratio_cpu", median(rest_c) / cpu[0]);
    rep.num("orbit_gather_records_filled", double(fresh->data().gather_cache ? fresh->data().gather_cache->filled() : 0));
    rep.num("orbit_gather_records", double(fresh->data().gather_cache ? fresh->data().gather_cache->size() : 0));
    const pm::Camera& probe = poses[poses.size() / 2];
    const pm::Frame warm = pm::render(scene, *fresh, probe, s.rs, s.ro);
    auto fresh2 = pm::PhotonMaps::build(scene, s.ps);
    const pm::Frame cold2 = pm::render(scene, *fresh2, probe, s.rs, s.ro);
    rep.num("orbit_pose_warm_equals_fresh_bitwise", same_bits(warm, cold2));
}

// Raw Embree and bare FLANN, single thread, best of several passes.
void bench_raw_libraries(const Loaded& l, const Setup& s, int size, Report& rep) {
    const int w = std::min(size, 256);
    const RayBatch batch = make_rays(*l.scene, l.scene->camera(), w, w);
    bench_embree(*l.scene, batch, rep);
    bench_flann(*l.maps, batch, s.rs, l.diagonal, rep);
}

// Thread scaling (wall; meaningful only on an otherwise idle machine).
void bench_threads(const Loaded& l, const Setup& s, Report& rep) {
    Timed b1, b2, r1, r2;
    pm::BuildOptions bo1, bo2;
    bo1.threads.threads = 1;
    bo2.threads.threads = 2;
    b1 = timed([&] { (void)pm::PhotonMaps::build(*l.scene, s.ps, bo1); });
    b2 = timed([&] { (void)pm::PhotonMaps::build(*l.scene, s.ps, bo2); });
    pm::RenderOptions o1 = s.ro, o2 = s.ro;
    o1.threads.threads = 1;
    o2.threads.threads = 2;
    r1 = timed([&] { (void)pm::render(*l.scene, *l.maps, l.scene->camera(), s.rs, o1); });
    r2 = timed([&] { (void)pm::render(*l.scene, *l.maps, l.scene->camera(), s.rs, o2); });
    rep.timed("threads1_maps", b1);
    rep.timed("threads2_maps", b2);
    rep.num("threads_maps_speedup", b1.wall / b2.wall);
    rep.timed("threads1_frame", r1);
    rep.timed("threads2_frame", r2);
    rep.num("threads_frame_speedup", r1.wall / r2.wall);
}

// Memory per stored photon.
void report_memory(const pm::PhotonMaps& maps, Report& rep) {
    const auto& md = maps.data();
    const std::size_t stored = md.global.size() + md.caustic.size();
    // Trees: FLANN's nodes, index and coordinates (the positions);
    // stores: the photon maps, i.e. trees plus packed photons.
    const std::size_t trees = md.global.tree().bytes() + md.caustic.tree().bytes() + md.irradiance.tree().bytes();
    const std::size_t stores = md.global.bytes() + md.caustic.bytes();
    std::size_t caches = 0;
    for (const auto* c : {&md.gather_cache, &md.caustic_cache})
        if (*c) caches += (*c)->bytes();
    rep.num("photons_stored", double(stored));
    rep.num("map_bytes", double(maps.bytes()));
    rep.num("bytes_per_photon", double(maps.bytes()) / double(std::max<std::size_t>(stored, 1)));
    rep.num("bytes_per_photon_trees", double(trees) / double(std::max<std::size_t>(stored, 1)));
    rep.num("bytes_per_photon_caches", double(caches) / double(std::max<std::size_t>(stored, 1)));
    rep.num("bytes_per_photon_store", double(stores) / double(std::max<std::size_t>(stored, 1)));
}

} // namespace

int main(int argc, char** argv) {
    std::optional<Options> o;
    try {
        o = parse_args(argc, argv);
    } catch (const pm::SettingsError& e) {
        std::cerr << "perf_bench: " << e.what() << "\n";
    }
    if (!o) return 2;
    try {
        Report rep;
        rep.str("load_at_start", uptime());
        rep.str("scene", o->scene_path);
        rep.str("quality", o->quality);
        rep.num("size", o->size);
        const Setup s = make_setup(*o, rep);
        const Loaded l = bench_cold(o->scene_path, s, rep);
        const pm::Frame cached_frame = bench_cached(l, s, o->quick, rep);
        bench_seed_noise(l, s, cached_frame, rep);
        if (!o->quick) {
            bench_orbit(l, s, o->orbit_frames, rep);
            bench_raw_libraries(l, s, o->size, rep);
            bench_threads(l, s, rep);
        }
        report_memory(*l.maps, rep);
        rep.str("load_at_end", uptime());
        if (!o->json_path.empty()) std::ofstream(o->json_path) << rep.json();
        return 0;
    } catch (const std::exception& e) {
        std::cerr << "perf_bench: " << e.what() << "\n";
        return 1;
    }
}
