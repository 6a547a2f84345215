#include "content_hash.hpp"

#include <photonmap/settings_io.hpp>

#include <openssl/evp.h>

#include <memory>
#include <stdexcept>

namespace pmd {

namespace {

std::string hex(const unsigned char* data, unsigned int n) {
    static const char* digits = "0123456789abcdef";
    std::string s(std::size_t(n) * 2, '0');
    for (unsigned int i = 0; i < n; ++i) {
        s[2 * i] = digits[data[i] >> 4];
        s[2 * i + 1] = digits[data[i] & 15];
    }
    return s;
}

} // namespace

std::string sha256_hex(std::span<const unsigned char> bytes) {
    std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx(EVP_MD_CTX_new(), EVP_MD_CTX_free);
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int n = 0;
    if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1 ||
        EVP_DigestUpdate(ctx.get(), bytes.data(), bytes.size()) != 1 ||
        EVP_DigestFinal_ex(ctx.get(), digest, &n) != 1)
        throw std::runtime_error("SHA-256 failed");
    return hex(digest, n);
}

std::string sha256_hex(std::string_view text) {
    return sha256_hex(std::span(reinterpret_cast<const unsigned char*>(text.data()), text.size()));
}

std::string scene_id(std::span<const unsigned char> bytes, const pm::PhotonSettings& settings,
                     const std::string& lighting) {
    // to_json writes the keys in a fixed order with every field present, so
    // "global_photons=200000" and no parameter give the same id.
    const std::string key = "photonmap-scene-v1\n" + sha256_hex(bytes) + "\n" + pm::to_json(settings) +
                            (lighting.empty() ? "" : "\nlighting\n" + lighting);
    return sha256_hex(key).substr(0, 16);
}

std::string path_id(std::string_view canonical_json) {
    return sha256_hex("photonmap-path-v1\n" + std::string(canonical_json)).substr(0, 16);
}

} // namespace pmd
