#include "json_prescan.hpp"

namespace pmd {

void prescan_json(std::span<const unsigned char> text, const JsonLimits& limits, const std::string& what) {
    std::size_t depth = 0, values = 0;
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
            ++values; // keys too: each costs a node of its own
            break;
        case '[':
        case '{':
            in_scalar = false;
            ++values;
            if (++depth > limits.max_depth)
                throw JsonTooLarge(what + ": JSON nested deeper than " + std::to_string(limits.max_depth) + " levels");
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
            if (!in_scalar) ++values; // a number or literal starts
            in_scalar = true;
        }
        if (values > limits.max_values)
            throw JsonTooLarge(what + ": JSON holds more than " + std::to_string(limits.max_values) +
                               " values (--max-json-values)");
    }
}

} // namespace pmd
