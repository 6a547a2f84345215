#pragma once
// A scan of JSON text before it is parsed. nlohmann::json builds the whole
// document first and applies no limit of its own, so 8 MiB of "[[[[" cost
// hundreds of MB and 16 MiB of small values over a GB before any check could
// run; a deep document also endangers the recursive walks made
// over it afterwards. This pass walks the bytes once with O(1) memory,
// skipping strings, and stops at the first limit crossed, so what is then
// parsed is bounded by the limits. It is the one scanner of the project: the
// glTF loader runs it on the JSON it is about to parse (LoadOptions::json),
// photonmapd on uploads and camera paths before any expensive work.
#include <photonmap/error.hpp>

#include <cstddef>
#include <limits>
#include <span>
#include <string>

namespace pm {

struct JsonLimits {
    std::size_t max_depth = 256; // arrays/objects inside each other
    std::size_t max_values = std::numeric_limits<std::size_t>::max(); // elements, members (keys count), scalars
};

struct JsonScan {
    enum class Crossed { nothing, depth, values };
    Crossed crossed = Crossed::nothing; // the first limit crossed; the scan stopped there
    std::size_t depth = 0;              // deepest nesting seen
    std::size_t values = 0;             // values seen
    // "nested deeper than 128 levels" or "more than 1000000 values"; empty when nothing was crossed.
    std::string message(const JsonLimits& limits) const;
};

// Malformed text is left to the parser: the scan only counts.
JsonScan scan_json(std::span<const unsigned char> text, const JsonLimits& limits = {});

// A scene's JSON past LoadOptions::json. crossed() says which limit, so that
// a caller can name its own setting for it (photonmapd: --max-json-depth).
class JsonLimitError : public SceneError {
public:
    JsonLimitError(const std::string& message, ErrorLocation where, JsonScan::Crossed crossed)
        : SceneError(message, std::move(where)), m_crossed(crossed) {}
    JsonScan::Crossed crossed() const { return m_crossed; }

private:
    JsonScan::Crossed m_crossed;
};

} // namespace pm
