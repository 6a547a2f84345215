#pragma once
// Everything photonmapd is configured with, all from the command line, with
// the defaults in one place.
#include "service_limits.hpp"
#include "tenants.hpp"

#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace pmd {

struct ServiceConfig {
    std::string host = "127.0.0.1";
    int port = 8080;                               // 0: any free port
    std::filesystem::path data_dir = "photonmapd-data";
    std::filesystem::path web_dir;                 // static files at /; empty: none
    std::size_t cache_bytes = std::size_t(2) << 30; // LRU budget for built scenes
    int render_threads = 2;                        // frames rendered at once (each uses the TBB pool)
    int build_threads = 2;                         // photon map builds at once (each starts when its predicted peak fits in free memory)
    int http_threads = 128;                        // connections served at once (ConnectionPool)
    std::size_t queue_length = 16;                 // frames waiting for a render worker before 429
    double request_timeout = 120.0;                // seconds: socket reads/writes and a frame's render wait
    int keep_alive_timeout = 5;                    // seconds an idle keep-alive connection is kept
    double head_timeout = 10.0;                    // seconds for a request line + headers, whole
    std::vector<std::string> cors_origins;         // --cors-origin (repeatable; "*": any origin)
    std::filesystem::path auth_tokens;             // --auth-tokens FILE; empty: no authentication
    std::string metrics_token;                     // --metrics-token: the operator's token for /metrics
    // --max-body-bytes-in-flight: request bodies read or handled at once,
    // over all connections (each reserves its length before it is read).
    std::size_t max_bodies_in_flight = std::size_t(256) << 20;
    TenantQuotas quotas;                           // --quota-* (per tenant; one tenant without tokens)
    bool log_requests = true;
    // Behind a scene-hashing proxy the replica taking an upload (POST
    // /v1/scenes hashes alike for every scene) is rarely the one that serves
    // it: store only, and let the scene's owner build on first use.
    bool build_on_upload = true;
    // SIGTERM: /healthz turns 503 "draining" at once, frames already queued
    // or rendering finish, and the process exits when idle or after this
    // many seconds, whichever comes first (0: cancel at once, as on SIGINT).
    double drain_seconds = 0.0;
    double cost_scale = 1.0;                       // --cost-scale: factor on predicted seconds (request_cost.hpp)
    Limits limits;
};

// Thrown for a bad command line; the message says which flag.
class UsageError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Parses argv. Returns false when --help/--version was handled (text printed).
// Throws UsageError.
bool parse_command_line(int argc, char** argv, ServiceConfig& config);
std::string usage_text();

} // namespace pmd
