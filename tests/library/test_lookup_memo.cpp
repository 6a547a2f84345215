// The per-block memo of record blends (src/render/lookup_memo.hpp): it
// answers only inside a block's scope, for the same source, within its reuse
// distance and normal cut-off, and forgets everything when the block ends.
#include "render/lookup_memo.hpp"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

namespace {

using pm::detail::LookupMemo;

const glm::vec3 kUp(0.0f, 1.0f, 0.0f);
const int kSourceA = 0, kSourceB = 1; // two distinct addresses stand for two caches

TEST(LookupMemo, ReusesWithinABlockNearbyOnly) {
    const LookupMemo::Scope block;
    const glm::vec3 p(1.0f, 0.0f, 2.0f), value(0.5f, 0.25f, 0.125f);
    const float radius = 0.4f; // reuse within kReuse * 0.4
    LookupMemo::keep(&kSourceA, p, kUp, radius, value);
    const float inside = 0.9f * LookupMemo::kReuse * radius, outside = 1.1f * LookupMemo::kReuse * radius;
    ASSERT_TRUE(LookupMemo::find(&kSourceA, p + glm::vec3(inside, 0, 0), kUp).has_value());
    EXPECT_EQ(*LookupMemo::find(&kSourceA, p + glm::vec3(inside, 0, 0), kUp), value);
    EXPECT_FALSE(LookupMemo::find(&kSourceA, p + glm::vec3(0, 0, outside), kUp).has_value());
    EXPECT_FALSE(LookupMemo::find(&kSourceB, p, kUp).has_value()) << "another cache's blend";
    const glm::vec3 tilted = glm::normalize(glm::vec3(0.1f, 1.0f, 0.0f)); // ~5.7 degrees
    EXPECT_FALSE(LookupMemo::find(&kSourceA, p, tilted).has_value());
}

TEST(LookupMemo, ForgetsWhenTheBlockEnds) {
    const glm::vec3 p(0.0f), value(1.0f);
    {
        const LookupMemo::Scope block;
        LookupMemo::keep(&kSourceA, p, kUp, 1.0f, value);
        EXPECT_TRUE(LookupMemo::find(&kSourceA, p, kUp).has_value());
    }
    EXPECT_FALSE(LookupMemo::find(&kSourceA, p, kUp).has_value()) << "outside any block";
    const LookupMemo::Scope next;
    EXPECT_FALSE(LookupMemo::find(&kSourceA, p, kUp).has_value()) << "the next block starts empty";
    LookupMemo::keep(&kSourceA, p, kUp, 1.0f, value);
    EXPECT_TRUE(LookupMemo::find(&kSourceA, p, kUp).has_value());
}

TEST(LookupMemo, KeepsNothingOutsideABlock) {
    LookupMemo::keep(&kSourceA, glm::vec3(0.0f), kUp, 1.0f, glm::vec3(1.0f));
    const LookupMemo::Scope block;
    EXPECT_FALSE(LookupMemo::find(&kSourceA, glm::vec3(0.0f), kUp).has_value());
}

} // namespace
