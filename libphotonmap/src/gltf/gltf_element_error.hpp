#pragma once
// Errors of the scene builder carry the element as validator errors do
// (Error::where().element, a JSON path), so callers need not parse what().
#include <photonmap/error.hpp>

#include <string>

namespace pm::detail {

[[noreturn]] inline void fail(const std::string& element, const std::string& message) {
    throw SceneError(message, ErrorLocation{"", element});
}

// Runs `read`; a SceneError without an element gets `element`.
template <class Read>
auto at_element(const std::string& element, Read read) {
    try {
        return read();
    } catch (const SceneError& e) {
        if (!e.where().element.empty()) throw;
        fail(element, e.what());
    }
}

} // namespace pm::detail
