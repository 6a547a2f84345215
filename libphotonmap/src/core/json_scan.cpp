#include <photonmap/json_scan.hpp>

namespace pm {

std::string JsonScan::message(const JsonLimits& limits) const {
    switch (crossed) {
    case Crossed::depth: return "nested deeper than " + std::to_string(limits.max_depth) + " levels";
    case Crossed::values: return "more than " + std::to_string(limits.max_values) + " values";
    case Crossed::nothing: break;
    }
    return {};
}

JsonScan scan_json(std::span<const unsigned char> text, const JsonLimits& limits) {
    JsonScan scan;
    std::size_t depth = 0;
    bool in_string = false, escaped = false, in_scalar = false;
    for (const unsigned char c : text) {
        if (in_string) {
            if (escaped) escaped = false;
            else if (c == '\\') escaped = true;
            else if (c == '"') in_string = false;
            continue;
        }
        switch (c) {
        case '"':
            in_string = true;
            in_scalar = false;
            ++scan.values; // keys too: each costs a node of its own
            break;
        case '[':
        case '{':
            in_scalar = false;
            ++scan.values;
            if (++depth > scan.depth) scan.depth = depth;
            if (depth > limits.max_depth) {
                scan.crossed = JsonScan::Crossed::depth;
                return scan;
            }
            break;
        case ']':
        case '}':
            in_scalar = false;
            if (depth > 0) --depth;
            break;
        case ',':
        case ':':
        case ' ':
        case '\t':
        case '\n':
        case '\r':
            in_scalar = false;
            break;
        default:
            if (!in_scalar) ++scan.values; // a number or literal starts
            in_scalar = true;
        }
        if (scan.values > limits.max_values) {
            scan.crossed = JsonScan::Crossed::values;
            return scan;
        }
    }
    return scan;
}

} // namespace pm
