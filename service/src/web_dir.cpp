#include "web_dir.hpp"

#include <system_error>

namespace pmd {

std::filesystem::path default_web_dir() {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        // <prefix>/bin/photonmapd -> <prefix>/share/photonmap/web
        const fs::path installed = exe.parent_path().parent_path() / PHOTONMAP_INSTALL_WEB_DIR;
        if (fs::is_regular_file(installed / "index.html", ec)) return installed;
    }
    const fs::path source = PHOTONMAP_SOURCE_WEB_DIR;
    if (fs::is_regular_file(source / "index.html", ec)) return source;
    return {};
}

} // namespace pmd
