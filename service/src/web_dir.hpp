#pragma once
#include <filesystem>

namespace pmd {

// The web viewer photonmapd serves at / when --web-dir is not given: the
// installed copy next to the binary (<prefix>/share/photonmap/web, found from
// /proc/self/exe so a relocated prefix still works), else clients/web of the
// source tree the binary was built from; empty when neither exists.
std::filesystem::path default_web_dir();

} // namespace pmd
