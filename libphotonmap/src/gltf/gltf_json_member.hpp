#pragma once
// One member of a parsed glTF JSON object, or null when `obj` is no object or
// lacks it: the loader's model mapping and the triangle count read the one
// document the validator parsed, and neither may throw on a missing member.
#include <nlohmann/json.hpp>

namespace pm::detail {

inline const nlohmann::json* json_member(const nlohmann::json& obj, const char* key) {
    if (!obj.is_object()) return nullptr;
    const auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
}

} // namespace pm::detail
