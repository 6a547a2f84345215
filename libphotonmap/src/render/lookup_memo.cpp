#include "lookup_memo.hpp"

#include <glm/geometric.hpp>

#include <array>
#include <cstddef>

namespace pm::detail {

namespace {

struct Entry {
    const void* source;
    glm::vec3 p, n;
    float reuse2; // squared reuse distance
    glm::vec3 value;
};

// A block's samples meet few distinct surfaces (direct, through the glass, ...).
constexpr std::size_t kEntries = 8;

struct Memo {
    bool open = false;
    std::size_t kept = 0; // entries written this block (the oldest is overwritten past kEntries)
    std::array<Entry, kEntries> entries;
};

thread_local Memo t_memo;

} // namespace

LookupMemo::Scope::Scope() {
    t_memo.open = true;
    t_memo.kept = 0;
}

LookupMemo::Scope::~Scope() {
    t_memo.open = false;
    t_memo.kept = 0;
}

std::optional<glm::vec3> LookupMemo::find(const void* source, const glm::vec3& p, const glm::vec3& n) {
    const Memo& m = t_memo;
    if (!m.open) return std::nullopt;
    const std::size_t count = m.kept < kEntries ? m.kept : kEntries;
    for (std::size_t i = 0; i < count; ++i) {
        const Entry& e = m.entries[i];
        if (e.source != source || glm::dot(e.n, n) < kMinCos) continue;
        const glm::vec3 d = p - e.p;
        if (glm::dot(d, d) < e.reuse2) return e.value;
    }
    return std::nullopt;
}

void LookupMemo::keep(const void* source, const glm::vec3& p, const glm::vec3& n, float radius,
                      const glm::vec3& value) {
    Memo& m = t_memo;
    if (!m.open) return;
    const float reuse = kReuse * radius;
    m.entries[m.kept % kEntries] = {source, p, n, reuse * reuse, value};
    ++m.kept;
}

} // namespace pm::detail
