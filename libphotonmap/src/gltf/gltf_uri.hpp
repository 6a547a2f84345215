#pragma once
// URIs of glTF buffers and images: data: URIs (base64 or percent-encoded),
// relative references resolved against the document's folder, and the
// policy for everything else.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pm::detail::gltf {

struct ResourceAccess {
    std::filesystem::path base_dir;
    bool allow_external_files = false;
};

struct DataUri {
    std::string media_type; // lower case, without parameters; empty when omitted
    std::vector<unsigned char> bytes;
};

bool is_data_uri(std::string_view uri);
// Parses "data:[<mediatype>][;key=value]*[;base64],<data>". On failure
// returns nothing and says why in `error`.
std::optional<DataUri> parse_data_uri(std::string_view uri, std::string& error);

enum class UriKind { relative, absolute, invalid };
// Classifies a URI that is not a data: URI. An absolute URI has a scheme
// ("http:", "file:"); a relative one is a path. `error` explains invalid ones.
UriKind classify_uri(std::string_view uri, std::string& error);

// Reads the file a relative URI names (percent-decoded, relative to
// base_dir), at most max_bytes of it; `file_size` receives its full size.
// Fails when external files are not allowed, the file is missing or cannot
// be read.
std::optional<std::vector<unsigned char>> read_relative_uri(const ResourceAccess& access, std::string_view uri,
                                                            std::size_t max_bytes, std::string& error,
                                                            std::uintmax_t* file_size = nullptr);

} // namespace pm::detail::gltf
