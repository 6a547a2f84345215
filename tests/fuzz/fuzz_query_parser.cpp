// libFuzzer target over photonmapd's query-string parsing (service/src/
// query_params.cpp): the bytes are a raw query string, split and
// percent-decoded the way the HTTP layer does before the parser sees it. The
// first byte picks the parser. The contract: every failure is a pmd::QueryError
// naming a parameter; a success is within the library's and the limits'
// ranges. Anything else (another exception, a crash, a sanitizer report) is a bug.
#include "query_params.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <variant>

namespace {

void check(bool ok, const char* what) {
    if (ok) return;
    std::fprintf(stderr, "fuzz_query_parser: %s\n", what);
    std::abort();
}

int hex(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

std::string decode(const std::string& s) {
    std::string out;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '+') out += ' ';
        else if (s[i] == '%' && i + 2 < s.size() && hex(s[i + 1]) >= 0 && hex(s[i + 2]) >= 0) {
            out += char(hex(s[i + 1]) * 16 + hex(s[i + 2]));
            i += 2;
        } else out += s[i];
    }
    return out;
}

pmd::QueryParams split(const std::string& q) {
    pmd::QueryParams params;
    std::size_t start = 0;
    while (start <= q.size()) {
        std::size_t end = q.find('&', start);
        if (end == std::string::npos) end = q.size();
        const std::string part = q.substr(start, end - start);
        if (!part.empty()) {
            const std::size_t eq = part.find('=');
            params.emplace_back(decode(part.substr(0, eq)), eq == std::string::npos ? "" : decode(part.substr(eq + 1)));
        }
        start = end + 1;
    }
    return params;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    const int which = data[0] % 4;
    const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
    const pmd::Limits limits;
    try {
        switch (which) {
        case 0: {
            const pm::PhotonSettings s = pmd::parse_photon_query(split(text), limits);
            pm::validate(s); // what the parser accepted, the library accepts
            check(s.global_photons <= limits.max_photons && s.caustic_photons <= limits.max_photons,
                  "photon count beyond the limit accepted");
            break;
        }
        case 1:
        case 2: {
            const pmd::FrameQuery q = pmd::parse_frame_query(split(text), limits, which == 1);
            pm::validate(q.render);
            check(std::uint64_t(q.render.width) * std::uint64_t(q.render.height) <= limits.max_pixels,
                  "pixel count beyond the limit accepted");
            check(q.render.spp <= limits.max_spp, "spp beyond the limit accepted");
            check(q.exposure > 0.0f && std::isfinite(q.exposure), "bad exposure accepted");
            check(q.wait_seconds >= 0.0 && q.wait_seconds <= limits.max_wait_seconds, "bad wait accepted");
            if (const auto* look = std::get_if<pmd::LookAtCamera>(&q.camera))
                check(std::isfinite(look->eye.x + look->eye.y + look->eye.z + look->target.x + look->target.y +
                                    look->target.z + look->yfov),
                      "non-finite camera accepted");
            break;
        }
        default: {
            const glm::vec3 v = pmd::parse_vec3("eye", text);
            check(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z), "non-finite vec3 accepted");
            break;
        }
        }
    } catch (const pmd::QueryError& e) {
        check(!e.parameter().empty() || std::string(e.what()).size() > 0, "QueryError without a message");
    }
    return 0;
}
