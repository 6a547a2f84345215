#include "gltf_precheck.hpp"

#include <algorithm>
#include <cctype>

namespace pmd {

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

} // namespace

bool is_scene_media_type(const std::string& content_type) {
    std::string t = lower(content_type.substr(0, content_type.find(';')));
    t.erase(std::remove_if(t.begin(), t.end(), [](unsigned char c) { return std::isspace(c); }), t.end());
    return t.empty() || t == "model/gltf-binary" || t == "model/gltf+json" || t == "application/json" ||
           t == "application/octet-stream";
}

} // namespace pmd
