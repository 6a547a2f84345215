#include "tenants.hpp"
#include "api_error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace pmd {

namespace {

const char* const kOwners = "owners";

std::string join(const std::vector<std::string>& names) {
    std::string out;
    for (const std::string& n : names) out += n + "\n";
    return out;
}

[[noreturn]] void over_quota(const std::string& what, std::size_t used, std::size_t limit, const std::string& flag,
                             int retry_after) {
    throw ApiError(429, "quota_exceeded",
                   "quota exceeded: " + what + " (" + std::to_string(used) + " of " + std::to_string(limit) + ", " +
                       flag + ")",
                   {{"Retry-After", std::to_string(retry_after)}});
}

} // namespace

Tenants::Tenants(SceneStore& store, const MapCache& cache, TenantQuotas quotas)
    : m_store(store), m_cache(cache), m_quotas(quotas) {}

std::vector<std::string> Tenants::owners_locked(const std::string& id) {
    std::vector<std::string> out;
    const std::optional<std::string> text = m_store.read_attachment(id, kOwners);
    if (!text) return out;
    std::istringstream in(*text);
    for (std::string line; std::getline(in, line);)
        if (!line.empty()) out.push_back(line);
    return out;
}

bool Tenants::owns(const std::string& id, const std::string& tenant) {
    if (tenant.empty()) return true;
    std::lock_guard lock(m_mutex);
    const std::vector<std::string> owners = owners_locked(id);
    return std::find(owners.begin(), owners.end(), tenant) != owners.end();
}

void Tenants::add_owner(const std::string& id, const std::string& tenant) {
    if (tenant.empty()) return;
    std::lock_guard lock(m_mutex);
    std::vector<std::string> owners = owners_locked(id);
    if (std::find(owners.begin(), owners.end(), tenant) != owners.end()) return;
    owners.push_back(tenant);
    m_store.write_attachment(id, kOwners, join(owners));
}

bool Tenants::remove_owner(const std::string& id, const std::string& tenant) {
    if (tenant.empty()) return true;
    std::lock_guard lock(m_mutex);
    std::vector<std::string> owners = owners_locked(id);
    owners.erase(std::remove(owners.begin(), owners.end(), tenant), owners.end());
    if (owners.empty()) return true;
    m_store.write_attachment(id, kOwners, join(owners));
    return false;
}

std::vector<StoredScene> Tenants::visible(const std::string& tenant) {
    std::vector<StoredScene> all = m_store.list();
    if (tenant.empty()) return all;
    std::vector<StoredScene> out;
    for (StoredScene& s : all)
        if (owns(s.id, tenant)) out.push_back(std::move(s));
    return out;
}

TenantUsage Tenants::usage(const std::string& tenant) {
    TenantUsage u;
    for (const StoredScene& s : visible(tenant)) {
        ++u.scenes;
        u.bytes += s.upload_bytes;
        const std::optional<CacheEntryInfo> info = m_cache.info(s.id);
        if (info && (info->status == BuildStatus::queued || info->status == BuildStatus::building)) ++u.builds;
    }
    return u;
}

void Tenants::check_upload(const std::string& tenant, std::size_t bytes, bool new_for_tenant, bool builds) {
    if (!new_for_tenant && !builds) return;
    const TenantUsage u = usage(tenant);
    if (new_for_tenant && u.scenes + 1 > m_quotas.scenes)
        over_quota("scenes stored", u.scenes, m_quotas.scenes, "--quota-scenes; delete some", 60);
    if (new_for_tenant && u.bytes + bytes > m_quotas.bytes)
        over_quota("bytes stored", u.bytes + bytes, m_quotas.bytes, "--quota-bytes; delete some", 60);
    if (builds && u.builds + 1 > m_quotas.builds)
        over_quota("builds queued or running", u.builds, m_quotas.builds, "--quota-builds; wait for them", 5);
}

void Tenants::take_frame(const std::string& tenant) {
    const double rate = m_quotas.frames_per_second;
    if (!(rate > 0.0)) return;
    const double burst = std::max(1.0, 2.0 * rate);
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard lock(m_bucket_mutex);
    auto [it, fresh] = m_buckets.try_emplace(tenant);
    Bucket& b = it->second;
    if (fresh) b.tokens = burst;
    else b.tokens = std::min(burst, b.tokens + rate * std::chrono::duration<double>(now - b.last).count());
    b.last = now;
    if (b.tokens < 1.0) {
        const int retry = int(std::ceil((1.0 - b.tokens) / rate));
        throw ApiError(429, "quota_exceeded",
                       "quota exceeded: more than " + std::to_string(rate).substr(0, 6) +
                           " frames per second (--quota-frames-per-second)",
                       {{"Retry-After", std::to_string(std::max(1, retry))}});
    }
    b.tokens -= 1.0;
}

void Tenants::take_work(const std::string& tenant, double predicted_seconds) {
    const double per_minute = m_quotas.work_seconds_per_minute;
    if (!(per_minute > 0.0)) return;
    const double rate = per_minute / 60.0;
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard lock(m_bucket_mutex);
    auto [it, fresh] = m_work.try_emplace(tenant);
    Bucket& b = it->second;
    if (fresh) b.tokens = per_minute;
    else b.tokens = std::min(per_minute, b.tokens + rate * std::chrono::duration<double>(now - b.last).count());
    b.last = now;
    // A request is taken while the bucket holds anything, and may overdraw
    // it: one request larger than a minute's quota is not refused forever.
    if (b.tokens <= 0.0) {
        const int retry = int(std::ceil(-b.tokens / rate + 1e-9));
        char msg[200];
        std::snprintf(msg, sizeof msg,
                      "quota exceeded: more than %.1f predicted seconds of work per minute (--quota-work-seconds); "
                      "this request is predicted at %.2f s",
                      per_minute, predicted_seconds);
        throw ApiError(429, "quota_exceeded", msg, {{"Retry-After", std::to_string(std::max(1, retry))}})
            .with_details({{"parameter", "--quota-work-seconds"}, {"predicted", predicted_seconds},
                           {"limit", per_minute}});
    }
    b.tokens -= predicted_seconds;
}

} // namespace pmd
