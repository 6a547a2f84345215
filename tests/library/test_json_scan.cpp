// pm::scan_json, the one JSON scanner (the glTF loader and photonmapd): depth
// and value counts, strings skipped whatever they hold, and the stop at the
// first limit crossed.
#include <photonmap/json_scan.hpp>

#include <gtest/gtest.h>

#include <string>

namespace {

pm::JsonScan scan(const std::string& text, pm::JsonLimits limits = {}) {
    return pm::scan_json({reinterpret_cast<const unsigned char*>(text.data()), text.size()}, limits);
}

TEST(JsonScan, CountsDepthAndValues) {
    const pm::JsonScan s = scan(R"({"a": [1, 2.5e3, true, null], "b": {"c": "d"}})");
    EXPECT_EQ(s.crossed, pm::JsonScan::Crossed::nothing);
    EXPECT_EQ(s.depth, 2u);
    // { a [ 1 2.5e3 true null ] b { c d }: objects, arrays, keys and scalars.
    EXPECT_EQ(s.values, 11u);
}

TEST(JsonScan, StringsAreSkippedWithTheirEscapes) {
    // Brackets, escaped quotes and backslashes inside strings are text.
    const pm::JsonScan s = scan(R"(["[[{{", "a\"]]", "\\", "\\\"[" ])");
    EXPECT_EQ(s.crossed, pm::JsonScan::Crossed::nothing);
    EXPECT_EQ(s.depth, 1u);
    EXPECT_EQ(s.values, 5u);
}

TEST(JsonScan, StopsAtTheFirstLimitCrossed) {
    const pm::JsonScan deep = scan(std::string(1000, '[') + std::string(1000, ']'), {.max_depth = 10});
    EXPECT_EQ(deep.crossed, pm::JsonScan::Crossed::depth);
    EXPECT_EQ(deep.depth, 11u); // stopped one level past the limit
    EXPECT_EQ(deep.message({.max_depth = 10}), "nested deeper than 10 levels");

    const pm::JsonScan many = scan("[1,2,3,4,5,6]", {.max_depth = 10, .max_values = 4});
    EXPECT_EQ(many.crossed, pm::JsonScan::Crossed::values);
    EXPECT_EQ(many.values, 5u);
    EXPECT_EQ(many.message({.max_depth = 10, .max_values = 4}), "more than 4 values");

    // At the limits exactly, nothing is crossed.
    EXPECT_EQ(scan("[[1]]", {.max_depth = 2, .max_values = 3}).crossed, pm::JsonScan::Crossed::nothing);
}

TEST(JsonScan, MalformedTextIsOnlyCounted) {
    const pm::JsonScan s = scan("]]]}{\"unterminated");
    EXPECT_EQ(s.crossed, pm::JsonScan::Crossed::nothing);
    EXPECT_EQ(s.depth, 1u);
}

} // namespace
