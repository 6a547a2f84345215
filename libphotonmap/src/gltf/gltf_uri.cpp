#include "gltf_uri.hpp"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <system_error>

namespace pm::detail::gltf {

namespace {

int hex_value(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

// %XX escapes to bytes; a '%' not followed by two hex digits is an error.
bool percent_decode(std::string_view in, std::string& out) {
    out.clear();
    out.reserve(in.size());
    for (std::size_t i = 0; i < in.size(); ++i) {
        if (in[i] != '%') {
            out.push_back(in[i]);
            continue;
        }
        if (i + 2 >= in.size()) return false;
        const int hi = hex_value(in[i + 1]), lo = hex_value(in[i + 2]);
        if (hi < 0 || lo < 0) return false;
        out.push_back(char(hi * 16 + lo));
        i += 2;
    }
    return true;
}

int base64_value(char c) {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+' || c == '-') return 62;
    if (c == '/' || c == '_') return 63;
    return -1;
}

// RFC 4648 base64 (the URL-safe alphabet too); padding optional, but only at the end.
bool base64_decode(std::string_view in, std::vector<unsigned char>& out, std::string& error) {
    out.clear();
    out.reserve(in.size() / 4 * 3 + 3);
    std::uint32_t acc = 0;
    int bits = 0;
    std::size_t padding = 0;
    for (std::size_t i = 0; i < in.size(); ++i) {
        const char c = in[i];
        if (c == '=') {
            ++padding;
            continue;
        }
        const int v = base64_value(c);
        if (v < 0 || padding > 0) {
            error = "invalid base64 data at character " + std::to_string(i);
            return false;
        }
        acc = (acc << 6) | std::uint32_t(v);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out.push_back((unsigned char)((acc >> bits) & 0xFFu));
        }
    }
    const std::size_t symbols = in.size() - padding;
    if (symbols % 4 == 1 || padding > 2 || (padding > 0 && (symbols + padding) % 4 != 0)) {
        error = "invalid base64 length";
        return false;
    }
    return true;
}

std::string lower(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = char(std::tolower((unsigned char)c));
    return out;
}

bool is_token_char(char c) {
    const auto u = (unsigned char)c;
    return u > 32 && u < 127 && !std::strchr("()<>@,;:\\\"/[]?=", c);
}

} // namespace

bool is_data_uri(std::string_view uri) {
    return uri.size() >= 5 && lower(uri.substr(0, 5)) == "data:";
}

std::optional<DataUri> parse_data_uri(std::string_view uri, std::string& error) {
    const std::string_view rest = uri.substr(5);
    const std::size_t comma = rest.find(',');
    if (comma == std::string_view::npos) {
        error = "data: URI without ',' before its data";
        return std::nullopt;
    }
    const std::string_view header = rest.substr(0, comma);
    const std::string_view payload = rest.substr(comma + 1);

    // Media type, then ";key=value" parameters, optionally ending in ";base64".
    DataUri out;
    bool base64 = false;
    std::size_t pos = header.find(';');
    const std::string_view type = header.substr(0, pos);
    if (!type.empty()) {
        const std::size_t slash = type.find('/');
        if (slash == std::string_view::npos || slash == 0 || slash + 1 == type.size() ||
            !std::all_of(type.begin(), type.end(), [](char c) { return c == '/' || is_token_char(c); }) ||
            type.find('/', slash + 1) != std::string_view::npos) {
            error = "invalid media type '" + std::string(type) + "'";
            return std::nullopt;
        }
        out.media_type = lower(type);
    }
    while (pos != std::string_view::npos) {
        const std::size_t next = header.find(';', pos + 1);
        const std::string_view param = header.substr(pos + 1, next == std::string_view::npos ? next : next - pos - 1);
        if (next == std::string_view::npos && lower(param) == "base64") {
            base64 = true;
        } else {
            const std::size_t eq = param.find('=');
            if (eq == std::string_view::npos || eq == 0) {
                error = "expecting 'key=value' parameter at character " + std::to_string(5 + pos + 1);
                return std::nullopt;
            }
        }
        pos = next;
    }

    std::string decoded;
    if (!percent_decode(payload, decoded)) {
        error = "invalid percent-encoding in data";
        return std::nullopt;
    }
    if (base64) {
        if (!base64_decode(decoded, out.bytes, error)) return std::nullopt;
    } else {
        out.bytes.assign(decoded.begin(), decoded.end());
    }
    return out;
}

UriKind classify_uri(std::string_view uri, std::string& error) {
    // A scheme is what precedes the first ':' when no '/', '?' or '#' comes first.
    const std::size_t colon = uri.find(':');
    const std::size_t delimiter = uri.find_first_of("/?#");
    if (colon != std::string_view::npos && (delimiter == std::string_view::npos || colon < delimiter)) {
        const std::string_view scheme = uri.substr(0, colon);
        if (scheme.empty()) {
            error = "empty scheme";
            return UriKind::invalid;
        }
        if (!std::isalpha((unsigned char)scheme[0]) ||
            !std::all_of(scheme.begin(), scheme.end(),
                         [](char c) { return std::isalnum((unsigned char)c) || c == '+' || c == '-' || c == '.'; })) {
            error = "invalid scheme '" + std::string(scheme) + "'";
            return UriKind::invalid;
        }
        return UriKind::absolute;
    }
    for (std::size_t i = 0; i < uri.size(); ++i) {
        const auto c = (unsigned char)uri[i];
        if (c < 0x20 || c == 0x7F) {
            error = "control character at position " + std::to_string(i);
            return UriKind::invalid;
        }
    }
    std::string decoded;
    if (!percent_decode(uri, decoded)) {
        error = "invalid percent-encoding";
        return UriKind::invalid;
    }
    if (uri.empty()) {
        error = "empty URI";
        return UriKind::invalid;
    }
    return UriKind::relative;
}

std::optional<std::vector<unsigned char>> read_relative_uri(const ResourceAccess& access, std::string_view uri,
                                                            std::size_t max_bytes, std::string& error,
                                                            std::uintmax_t* file_size) {
    if (!access.allow_external_files) {
        error = "external uri '" + std::string(uri) +
                "' refused: only self-contained input (GLB or data: URIs) is accepted";
        return std::nullopt;
    }
    // Strip a query or fragment; the path part is percent-decoded (a literal
    // file name with '%' or spaces is tried as written when that fails).
    std::string_view path_part = uri.substr(0, uri.find_first_of("?#"));
    std::string decoded;
    if (!percent_decode(path_part, decoded)) decoded.assign(path_part);
    std::error_code ec;
    std::filesystem::path file = access.base_dir / std::filesystem::u8path(decoded);
    if (!std::filesystem::is_regular_file(file, ec)) {
        const std::filesystem::path literal = access.base_dir / std::filesystem::u8path(std::string(path_part));
        if (!std::filesystem::is_regular_file(literal, ec)) {
            error = "resource not found (" + std::string(uri) + ")";
            return std::nullopt;
        }
        file = literal;
    }
    std::ifstream in(file, std::ios::binary);
    if (!in) {
        error = "cannot open resource (" + std::string(uri) + ")";
        return std::nullopt;
    }
    const std::uintmax_t size = std::filesystem::file_size(file, ec);
    if (ec) {
        error = "cannot read resource (" + std::string(uri) + ")";
        return std::nullopt;
    }
    if (file_size) *file_size = size;
    const std::size_t n = std::size_t(std::min<std::uintmax_t>(size, max_bytes));
    std::vector<unsigned char> bytes(n);
    if (n > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(n))) {
        error = "cannot read resource (" + std::string(uri) + ")";
        return std::nullopt;
    }
    return bytes;
}

} // namespace pm::detail::gltf
