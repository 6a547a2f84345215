#include "log_text.hpp"

#include <cstdio>

namespace pmd {

std::string log_escape(std::string_view text, std::size_t max_length) {
    std::string out;
    out.reserve(text.size() < max_length ? text.size() : max_length);
    for (std::size_t i = 0; i < text.size(); ++i) {
        if (out.size() >= max_length) {
            out += "...";
            break;
        }
        const auto c = static_cast<unsigned char>(text[i]);
        if (c < 0x20 || c >= 0x7f || c == '\\') {
            char buf[5];
            std::snprintf(buf, sizeof buf, "\\x%02x", c);
            out += buf;
        } else {
            out += char(c);
        }
    }
    return out;
}

} // namespace pmd
