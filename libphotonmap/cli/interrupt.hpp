#pragma once
// Ctrl-C (SIGINT) and SIGTERM cancel the running build or render through the
// library's CancelToken; a second signal ends the process at once.
#include <photonmap/progress.hpp>

namespace pm::cli {

// The token the handlers set; installs them on first use.
const CancelToken& interrupt_token();

// The signal that set the token (SIGINT or SIGTERM), 0 when none did.
int interrupt_signal();

} // namespace pm::cli
