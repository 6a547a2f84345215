#include "service_config.hpp"

#include <photonmap/version.hpp>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>

namespace pmd {

namespace {

long long parse_int(const std::string& flag, const std::string& v, long long lo, long long hi) {
    long long n = 0;
    const auto r = std::from_chars(v.data(), v.data() + v.size(), n);
    if (v.empty() || r.ec != std::errc() || r.ptr != v.data() + v.size() || n < lo || n > hi)
        throw UsageError(flag + ": '" + v + "' is not an integer in [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "]");
    return n;
}

double parse_seconds(const std::string& flag, const std::string& v) {
    double d = 0;
    const auto r = std::from_chars(v.data(), v.data() + v.size(), d);
    if (v.empty() || r.ec != std::errc() || r.ptr != v.data() + v.size() || !(d >= 0.0) || !std::isfinite(d))
        throw UsageError(flag + ": '" + v + "' is not a number of seconds");
    return d;
}

// "1048576", "512K", "64M", "2G" (binary multiples).
std::size_t parse_bytes(const std::string& flag, const std::string& v) {
    std::string digits = v;
    std::size_t mult = 1;
    if (!digits.empty()) {
        const char s = char(std::toupper(static_cast<unsigned char>(digits.back())));
        if (s == 'K' || s == 'M' || s == 'G' || s == 'T') {
            mult = s == 'K' ? 1ull << 10 : s == 'M' ? 1ull << 20 : s == 'G' ? 1ull << 30 : 1ull << 40;
            digits.pop_back();
        }
    }
    const long long n = parse_int(flag, digits, 0, (1ll << 50));
    return std::size_t(n) * mult;
}

} // namespace

std::string usage_text() {
    return R"(usage: photonmapd [options]
  --host ADDR              address to listen on (default 127.0.0.1)
  --port N                 port (default 8080; 0 = any free port, printed on stdout)
  --data-dir DIR           where uploaded scenes persist (default ./photonmapd-data)
  --web-dir DIR            static files served at / (default: <prefix>/share/photonmap/web
                           beside the binary, else clients/web of the source tree)
  --no-web                 serve no static files
  --cache-bytes N          byte budget for built scenes in memory, e.g. 2G (default 2G)
  --render-threads N       frames rendered at once (default 2)
  --build-threads N        photon map builds at once, each when its predicted peak fits in free memory
                           (default 2)
  --http-threads N         connections served at once (default 128); when all are busy the one
                           waiting longest for its request head is closed to make room
  --queue-length N         frames waiting for a render worker before 429 (default 16)
  --max-body-bytes N       largest upload after Content-Encoding, e.g. 256M (default 64M; larger: 413)
  --max-body-bytes-in-flight N  request body bytes read or handled at once over all connections; each
                           body reserves its Content-Length (chunked or compressed: --max-body-bytes)
                           before it is read, and past this answers 503 at once (default 256M; 0: none)
  --max-pixels N           largest width x height (default 4194304 = 2048 x 2048)
  --max-spp N              most samples per pixel (default 1024)
  --max-photons N          most global or caustic photons per scene (default 50000000)
  --max-wait-seconds S     longest a frame waits for a build before 503 (default 60)
  --max-path-frames N      most frames in a camera path (default 10000)
  --max-triangles N        most triangles of a scene after instancing (default 2000000; more: 422)
  --max-texture-bytes N    most bytes a scene's decoded images may take (textures with their mip levels,
                           and the environment image), checked from each image's header before it is
                           decoded (default 512M; more: 422 naming the image)
  --max-json-depth N       deepest JSON nesting of an upload or path (default 128; deeper: 422/400)
  --max-json-values N      most JSON values of an upload or path (default 1000000; more: 422/400)
  --max-waiting-frames N   frames waiting for a build at once; more answer 503 at once (default 32)
  --max-build-bytes N      largest predicted peak of a photon map build (default: --cache-bytes, at
                           least 256M; more: 413)
  --max-build-seconds S    longest predicted build (default 5 x --request-timeout; more: 413); a build
                           that overruns its prediction past the model's bound is stopped
  --max-frame-seconds S    longest predicted frame (default: --request-timeout; more: 413)
  --max-progressive-seconds S  longest time_budget of a progressive stream (progressive=1) or a
                           converged frame (quality=converge); longer ones are cut to it (default 300)
  --cost-scale F           factor on the cost model's predicted seconds, for a machine faster (< 1) or
                           slower (> 1) than the one it was fit on (default 1)
  --request-timeout S      socket read/write timeout and longest wait for a render (default 120)
  --keep-alive-timeout S   idle keep-alive connections are closed after S seconds (default 5)
  --no-build-on-upload     store uploads without building; the first GET of the scene or a frame builds
                           (for replicas behind a proxy that hashes on the scene id)
  --drain-seconds S        on SIGTERM report not-ready on /healthz and finish queued and running frames,
                           exiting when idle or after S seconds (default 0: cancel them at once)
  --head-timeout S         a request line + headers must arrive within S seconds (default 10)
  --cors-origin ORIGIN     allow cross-origin requests from ORIGIN (repeatable; * = any)
  --auth-tokens FILE       require Authorization: Bearer TOKEN; FILE has one "TOKEN TENANT" per line
  --metrics-token TOKEN    the operator's bearer token: /metrics needs it (tenants' tokens get 403), and
                           /healthz shows its details only with it (default: /metrics is open on a
                           server without --auth-tokens, refused to tenants on one with them)
  --metrics-token-file F   the same token read from file F (its first line; a mounted Secret)
  --quota-scenes N         scenes a tenant may store (default 1000; more: 429)
  --quota-bytes N          upload bytes a tenant may store, e.g. 4G (default 4G; more: 429)
  --quota-builds N         builds a tenant may have queued or running (default 8; more: 429)
  --quota-paths N          camera paths a tenant may store (default 256; more: 429)
  --quota-path-bytes N     camera path bytes a tenant may store, e.g. 64M (default 64M; more: 429)
  --quota-work-seconds S   predicted seconds of builds and frames a tenant may ask per minute
                           (default 0 = unlimited; more: 429 with Retry-After)
  --quota-frames-per-second R  frames a tenant may ask per second (default 0 = unlimited; more: 429)
  --quiet                  no request log on stderr
  --help, --version
)";
}

bool parse_command_line(int argc, char** argv, ServiceConfig& c) {
    using Setter = std::function<void(const std::string& flag, const std::string& value)>;
    const std::map<std::string, Setter> flags = {
        {"--host", [&](auto&, auto& v) { c.host = v; }},
        {"--port", [&](auto& f, auto& v) { c.port = int(parse_int(f, v, 0, 65535)); }},
        {"--data-dir", [&](auto&, auto& v) { c.data_dir = v; }},
        {"--web-dir", [&](auto&, auto& v) { c.web_dir = v; }},
        {"--cache-bytes", [&](auto& f, auto& v) { c.cache_bytes = parse_bytes(f, v); }},
        {"--render-threads", [&](auto& f, auto& v) { c.render_threads = int(parse_int(f, v, 1, 256)); }},
        {"--build-threads", [&](auto& f, auto& v) { c.build_threads = int(parse_int(f, v, 1, 64)); }},
        {"--http-threads", [&](auto& f, auto& v) { c.http_threads = int(parse_int(f, v, 1, 4096)); }},
        {"--queue-length", [&](auto& f, auto& v) { c.queue_length = std::size_t(parse_int(f, v, 0, 1'000'000)); }},
        {"--max-body-bytes", [&](auto& f, auto& v) { c.limits.max_body_bytes = parse_bytes(f, v); }},
        {"--max-pixels", [&](auto& f, auto& v) { c.limits.max_pixels = std::uint64_t(parse_int(f, v, 1, 1ll << 40)); }},
        {"--max-spp", [&](auto& f, auto& v) { c.limits.max_spp = int(parse_int(f, v, 1, 65536)); }},
        {"--max-photons", [&](auto& f, auto& v) { c.limits.max_photons = std::uint64_t(parse_int(f, v, 0, 200'000'000)); }},
        {"--max-wait-seconds", [&](auto& f, auto& v) { c.limits.max_wait_seconds = parse_seconds(f, v); }},
        {"--max-path-frames", [&](auto& f, auto& v) { c.limits.max_path_frames = int(parse_int(f, v, 1, 1'000'000)); }},
        {"--max-triangles", [&](auto& f, auto& v) { c.limits.max_triangles = std::uint64_t(parse_int(f, v, 1, 1ll << 25)); }},
        {"--max-texture-bytes", [&](auto& f, auto& v) { c.limits.max_texture_bytes = parse_bytes(f, v); }},
        {"--max-json-depth", [&](auto& f, auto& v) { c.limits.json.max_depth = std::size_t(parse_int(f, v, 1, 100000)); }},
        {"--max-json-values", [&](auto& f, auto& v) { c.limits.json.max_values = std::size_t(parse_int(f, v, 1, 1ll << 32)); }},
        {"--max-waiting-frames", [&](auto& f, auto& v) { c.limits.max_waiting_frames = int(parse_int(f, v, 0, 100000)); }},
        {"--max-build-bytes", [&](auto& f, auto& v) { c.limits.max_build_bytes = parse_bytes(f, v); }},
        {"--max-build-seconds", [&](auto& f, auto& v) { c.limits.max_build_seconds = parse_seconds(f, v); }},
        {"--max-frame-seconds", [&](auto& f, auto& v) { c.limits.max_frame_seconds = parse_seconds(f, v); }},
        {"--max-progressive-seconds", [&](auto& f, auto& v) {
             c.limits.max_progressive_seconds = parse_seconds(f, v);
             if (!(c.limits.max_progressive_seconds > 0.0)) throw UsageError(f + ": must be > 0");
         }},
        {"--quota-work-seconds", [&](auto& f, auto& v) { c.quotas.work_seconds_per_minute = parse_seconds(f, v); }},
        {"--cost-scale", [&](auto& f, auto& v) {
             c.cost_scale = parse_seconds(f, v);
             if (!(c.cost_scale > 0.0)) throw UsageError(f + ": must be > 0");
         }},
        {"--request-timeout", [&](auto& f, auto& v) { c.request_timeout = parse_seconds(f, v); }},
        {"--drain-seconds", [&](auto& f, auto& v) { c.drain_seconds = parse_seconds(f, v); }},
        {"--keep-alive-timeout", [&](auto& f, auto& v) { c.keep_alive_timeout = int(parse_int(f, v, 1, 3600)); }},
        {"--head-timeout", [&](auto& f, auto& v) { c.head_timeout = parse_seconds(f, v); }},
        {"--cors-origin", [&](auto&, auto& v) { c.cors_origins.push_back(v); }},
        {"--auth-tokens", [&](auto&, auto& v) { c.auth_tokens = v; }},
        {"--metrics-token", [&](auto& f, auto& v) {
             if (v.size() < 16) throw UsageError(f + ": a token of at least 16 characters");
             c.metrics_token = v;
         }},
        {"--metrics-token-file", [&](auto& f, auto& v) {
             std::FILE* in = std::fopen(v.c_str(), "r");
             if (!in) throw UsageError(f + ": cannot read " + v);
             char line[512] = {};
             const bool got = std::fgets(line, sizeof line, in) != nullptr;
             std::fclose(in);
             std::string token = got ? line : "";
             while (!token.empty() && std::isspace(static_cast<unsigned char>(token.back()))) token.pop_back();
             if (token.size() < 16) throw UsageError(f + ": " + v + " must hold a token of at least 16 characters");
             c.metrics_token = token;
         }},
        {"--max-body-bytes-in-flight", [&](auto& f, auto& v) { c.max_bodies_in_flight = parse_bytes(f, v); }},
        {"--quota-paths", [&](auto& f, auto& v) { c.quotas.paths = std::size_t(parse_int(f, v, 0, 1ll << 40)); }},
        {"--quota-path-bytes", [&](auto& f, auto& v) { c.quotas.path_bytes = parse_bytes(f, v); }},
        {"--quota-scenes", [&](auto& f, auto& v) { c.quotas.scenes = std::size_t(parse_int(f, v, 0, 1ll << 40)); }},
        {"--quota-bytes", [&](auto& f, auto& v) { c.quotas.bytes = parse_bytes(f, v); }},
        {"--quota-builds", [&](auto& f, auto& v) { c.quotas.builds = std::size_t(parse_int(f, v, 0, 1ll << 20)); }},
        {"--quota-frames-per-second", [&](auto& f, auto& v) { c.quotas.frames_per_second = parse_seconds(f, v); }},
    };
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--help" || a == "-h") {
            std::fputs(usage_text().c_str(), stdout);
            return false;
        }
        if (a == "--version") {
            std::printf("photonmapd %s\n", pm::kVersion);
            return false;
        }
        if (a == "--quiet") {
            c.log_requests = false;
            continue;
        }
        if (a == "--no-build-on-upload") {
            c.build_on_upload = false;
            continue;
        }
        if (a == "--no-web") {
            c.web_dir.clear();
            continue;
        }
        std::string value;
        bool has_value = false;
        if (const auto eq = a.find('='); a.rfind("--", 0) == 0 && eq != std::string::npos) {
            value = a.substr(eq + 1);
            a = a.substr(0, eq);
            has_value = true;
        }
        const auto it = flags.find(a);
        if (it == flags.end()) throw UsageError("unknown option '" + a + "'\n" + usage_text());
        if (!has_value) {
            if (i + 1 >= argc) throw UsageError(a + ": needs a value");
            value = argv[++i];
        }
        it->second(a, value);
    }
    if (c.request_timeout < 1.0) throw UsageError("--request-timeout: must be at least 1 second");
    if (c.head_timeout < 0.1) throw UsageError("--head-timeout: must be at least 0.1 second");
    return true;
}

} // namespace pmd
