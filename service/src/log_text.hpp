#pragma once
// Client-controlled text (paths, methods, messages) written to the log:
// control characters, DEL, bytes >= 0x80 and backslashes become \xNN, so a
// request can neither start a new log line nor send terminal escapes.
#include <string>
#include <string_view>

namespace pmd {

std::string log_escape(std::string_view text, std::size_t max_length = 512);

} // namespace pmd
