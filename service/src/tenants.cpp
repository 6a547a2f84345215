#include "tenants.hpp"
#include "api_error.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace pmd {

namespace {

const char* const kOwners = "owners";

[[noreturn]] void over_quota(const std::string& what, std::size_t used, std::size_t limit, const std::string& flag,
                             int retry_after) {
    throw ApiError(429, "quota_exceeded",
                   "quota exceeded: " + what + " (" + std::to_string(used) + " of " + std::to_string(limit) + ", " +
                       flag + ")",
                   {{"Retry-After", std::to_string(retry_after)}});
}

// One line per owner: the tenant, a tab, its record as JSON. A line without
// a tab (the format before per-tenant records) is a tenant whose name and
// created time are the scene's.
std::string owner_line(const OwnerRecord& r) {
    return r.tenant + "\t" +
           nlohmann::json{{"name", r.name},
                          {"created", r.created},
                          {"shown_from_ms", r.shown_from_ms},
                          {"shown_until_ms", r.shown_until_ms}}
               .dump() +
           "\n";
}

std::vector<OwnerRecord> parse_owners(const std::string& text) {
    std::vector<OwnerRecord> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        if (line.empty()) continue;
        OwnerRecord r;
        const auto tab = line.find('\t');
        r.tenant = line.substr(0, tab);
        if (tab != std::string::npos) {
            try {
                const nlohmann::json j = nlohmann::json::parse(line.substr(tab + 1));
                r.name = j.value("name", "");
                r.created = j.value("created", "");
                r.shown_from_ms = j.value("shown_from_ms", std::int64_t(0));
                r.shown_until_ms = j.value("shown_until_ms", std::int64_t(0));
            } catch (const std::exception&) {
                // A damaged record keeps the ownership; the view falls back to the scene's.
            }
        }
        if (!r.tenant.empty()) out.push_back(std::move(r));
    }
    return out;
}

bool is_path_of(const std::string& attachment, const std::string& tenant) {
    const std::string suffix = tenant.empty() ? ".json" : "@" + tenant + ".json";
    if (attachment.size() <= suffix.size() || attachment.compare(attachment.size() - suffix.size(), suffix.size(), suffix) != 0)
        return false;
    return tenant.empty() ? attachment.find('@') == std::string::npos : true;
}

TenantUsage& operator+=(TenantUsage& a, const TenantUsage& b) {
    a.scenes += b.scenes;
    a.bytes += b.bytes;
    a.builds += b.builds;
    a.paths += b.paths;
    a.path_bytes += b.path_bytes;
    return a;
}

} // namespace

std::int64_t now_ms() {
    return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
        .count();
}

Tenants::Tenants(SceneStore& store, const MapCache& cache, TenantQuotas quotas)
    : m_store(store), m_cache(cache), m_quotas(quotas) {}

std::string Tenants::path_attachment(const std::string& path_id, const std::string& tenant) {
    return tenant.empty() ? path_id + ".json" : path_id + "@" + tenant + ".json";
}

const std::vector<OwnerRecord>& Tenants::owners_locked(const std::string& id) {
    // The same work whether or not the scene exists: one stat, one map lookup
    // (a 404 for another tenant's id takes as long as for an unknown one).
    const std::optional<AttachmentVersion> version = m_store.attachment_version(id, kOwners);
    CachedOwners& cached = m_owners[id];
    if (version != cached.version || (version && cached.owners.empty())) {
        cached.version = version;
        cached.owners.clear();
        if (version)
            if (const std::optional<std::string> text = m_store.read_attachment(id, kOwners))
                cached.owners = parse_owners(*text);
    }
    if (!version && cached.owners.empty()) {
        // Keep the cache to the ids that exist: an unknown id leaves nothing.
        static const std::vector<OwnerRecord> none;
        m_owners.erase(id);
        return none;
    }
    return cached.owners;
}

void Tenants::write_owners_locked(const std::string& id, const std::vector<OwnerRecord>& owners) {
    std::string text;
    for (const OwnerRecord& r : owners) text += owner_line(r);
    m_store.write_attachment(id, kOwners, text);
    m_owners.erase(id); // read again (with its new version) on next use
}

bool Tenants::owns(const std::string& id, const std::string& tenant) {
    std::lock_guard lock(m_mutex);
    const std::vector<OwnerRecord>& owners = owners_locked(id);
    if (tenant.empty()) return true;
    return std::any_of(owners.begin(), owners.end(), [&](const OwnerRecord& r) { return r.tenant == tenant; });
}

std::optional<OwnerRecord> Tenants::record(const std::string& id, const std::string& tenant) {
    if (tenant.empty()) return std::nullopt;
    std::lock_guard lock(m_mutex);
    for (const OwnerRecord& r : owners_locked(id))
        if (r.tenant == tenant) return r;
    return std::nullopt;
}

std::string Tenants::owners_text(const OwnerRecord& record) {
    return record.tenant.empty() ? std::string() : owner_line(record);
}

bool Tenants::add_owner(const std::string& id, const OwnerRecord& record) {
    if (record.tenant.empty()) return false;
    std::lock_guard lock(m_mutex);
    std::vector<OwnerRecord> owners = owners_locked(id);
    const auto it = std::find_if(owners.begin(), owners.end(), [&](const OwnerRecord& r) { return r.tenant == record.tenant; });
    if (it != owners.end()) return false; // an owner already: its view stays as it was
    owners.push_back(record);
    write_owners_locked(id, owners);
    return true;
}

bool Tenants::remove_owner(const std::string& id, const std::string& tenant) {
    if (tenant.empty()) return true;
    std::lock_guard lock(m_mutex);
    std::vector<OwnerRecord> owners = owners_locked(id);
    owners.erase(std::remove_if(owners.begin(), owners.end(), [&](const OwnerRecord& r) { return r.tenant == tenant; }),
                 owners.end());
    if (owners.empty()) return true;
    for (const auto& [name, size] : m_store.attachments(id))
        if (name != kOwners && is_path_of(name, tenant)) m_store.remove_attachment(id, name);
    write_owners_locked(id, owners);
    return false;
}

std::vector<StoredScene> Tenants::visible(const std::string& tenant) {
    std::vector<StoredScene> all = m_store.list();
    if (tenant.empty()) return all;
    std::vector<StoredScene> out;
    for (StoredScene& s : all)
        if (const std::optional<OwnerRecord> r = record(s.id, tenant)) {
            if (!r->created.empty()) {
                s.name = r->name;
                s.created = r->created;
            }
            out.push_back(std::move(s));
        }
    std::stable_sort(out.begin(), out.end(), [](const StoredScene& a, const StoredScene& b) { return a.created < b.created; });
    return out;
}

TenantUsage Tenants::usage(const std::string& tenant) { return usage_locked(tenant); }

TenantUsage Tenants::usage_locked(const std::string& tenant) {
    TenantUsage u;
    const std::int64_t now = now_ms();
    for (const StoredScene& s : visible(tenant)) {
        ++u.scenes;
        u.bytes += s.upload_bytes;
        const std::optional<CacheEntryInfo> info = m_cache.info(s.id);
        bool building = info && (info->status == BuildStatus::queued || info->status == BuildStatus::building);
        // A build shown to this tenant and not finished yet counts as its own.
        if (!building && info && info->status == BuildStatus::ready)
            if (const std::optional<OwnerRecord> r = record(s.id, tenant)) building = r->shown_until_ms > now;
        if (building) ++u.builds;
        for (const auto& [name, size] : m_store.attachments(s.id))
            if (name != kOwners && is_path_of(name, tenant)) {
                ++u.paths;
                u.path_bytes += size;
            }
    }
    return u;
}

Tenants::Reservation& Tenants::Reservation::operator=(Reservation&& o) noexcept {
    if (this != &o) {
        release();
        m_owner = o.m_owner;
        m_tenant = std::move(o.m_tenant);
        m_held = o.m_held;
        o.m_owner = nullptr;
    }
    return *this;
}

void Tenants::Reservation::release() {
    if (m_owner) m_owner->unreserve(m_tenant, m_held);
    m_owner = nullptr;
}

void Tenants::unreserve(const std::string& tenant, const TenantUsage& held) {
    std::lock_guard lock(m_quota_mutex);
    TenantUsage& p = m_pending[tenant];
    p.scenes -= std::min(p.scenes, held.scenes);
    p.bytes -= std::min(p.bytes, held.bytes);
    p.builds -= std::min(p.builds, held.builds);
    p.paths -= std::min(p.paths, held.paths);
    p.path_bytes -= std::min(p.path_bytes, held.path_bytes);
    if (p.scenes == 0 && p.bytes == 0 && p.builds == 0 && p.paths == 0 && p.path_bytes == 0) m_pending.erase(tenant);
}

Tenants::Reservation Tenants::reserve_upload(const std::string& tenant, std::size_t bytes, bool new_for_tenant,
                                             bool builds) {
    if (!new_for_tenant && !builds) return {};
    // One request at a time from the check to the reservation: what it
    // reserves counts for the next one until its scene is stored.
    std::lock_guard lock(m_quota_mutex);
    TenantUsage u = usage_locked(tenant);
    if (const auto it = m_pending.find(tenant); it != m_pending.end()) u += it->second;
    if (new_for_tenant && u.scenes + 1 > m_quotas.scenes)
        over_quota("scenes stored", u.scenes, m_quotas.scenes, "--quota-scenes; delete some", 60);
    if (new_for_tenant && u.bytes + bytes > m_quotas.bytes)
        over_quota("bytes stored", u.bytes + bytes, m_quotas.bytes, "--quota-bytes; delete some", 60);
    if (builds && u.builds + 1 > m_quotas.builds)
        over_quota("builds queued or running", u.builds, m_quotas.builds, "--quota-builds; wait for them", 5);
    TenantUsage held;
    held.scenes = new_for_tenant ? 1 : 0;
    held.bytes = new_for_tenant ? bytes : 0;
    held.builds = builds ? 1 : 0;
    m_pending[tenant] += held;
    return Reservation(this, tenant, held);
}

Tenants::Reservation Tenants::reserve_path(const std::string& tenant, std::size_t bytes) {
    std::lock_guard lock(m_quota_mutex);
    TenantUsage u = usage_locked(tenant);
    if (const auto it = m_pending.find(tenant); it != m_pending.end()) u += it->second;
    if (u.paths + 1 > m_quotas.paths)
        over_quota("camera paths stored", u.paths, m_quotas.paths, "--quota-paths; delete scenes to free them", 60);
    if (u.path_bytes + bytes > m_quotas.path_bytes)
        over_quota("camera path bytes stored", u.path_bytes + bytes, m_quotas.path_bytes,
                   "--quota-path-bytes; delete scenes to free them", 60);
    TenantUsage held;
    held.paths = 1;
    held.path_bytes = bytes;
    m_pending[tenant] += held;
    return Reservation(this, tenant, held);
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
