#pragma once
// A scan of JSON text before it is parsed: nlohmann::json builds the whole
// document first and applies no depth limit, so 8 MiB of "[[[[" cost 695 MB
// and 16 MiB of small values 1.24 GB before any check could run (issue 12,
// H3). This pass walks the bytes once with O(1) memory, skipping strings, and
// refuses text nested deeper than `max_depth` or holding more than
// `max_values` values, so what is then parsed is bounded by the limits.
#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>

namespace pmd {

struct JsonLimits {
    std::size_t max_depth = 128;        // arrays/objects inside each other
    std::size_t max_values = 1'000'000; // values (each element, member, scalar) in the document
};

class JsonTooLarge : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Throws JsonTooLarge naming `what` and the limit crossed. Malformed text is
// left to the parser (the scan only counts).
void prescan_json(std::span<const unsigned char> text, const JsonLimits& limits, const std::string& what);

} // namespace pmd
