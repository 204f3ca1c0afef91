#include "codec/texture_cache.h"

#include <cstdio>
#include <filesystem>
#include <map>

#include "codec/ktx2.h"
#include "util/error.h"

namespace fs = std::filesystem;

namespace voltex {

uint64_t fnv1a64(const uint8_t* data, std::size_t n, uint64_t h) {
    for (std::size_t i = 0; i < n; ++i) {
        h ^= data[i];
        h *= 0x100000001b3ull;
    }
    return h;
}

std::string hash_hex(const std::string& text) {
    char b[17];
    std::snprintf(b, sizeof b, "%016llx",
                  static_cast<unsigned long long>(fnv1a64(reinterpret_cast<const uint8_t*>(text.data()), text.size())));
    return b;
}

std::string file_identity(const std::string& path) {
    std::error_code ec;
    auto size = fs::file_size(path, ec);
    auto time = fs::last_write_time(path, ec);
    return fs::absolute(path, ec).string() + "|" + std::to_string(ec ? 0 : size) + "|" +
           std::to_string(time.time_since_epoch().count());
}

std::string cache_entry_path(const std::string& dir, const std::string& key) {
    return (fs::path(dir) / (key + ".ktx2")).string();
}

CacheResult cache_load(const std::string& dir, const std::string& key, Encoding e,
                       const std::array<uint32_t, 3>& dims) {
    CacheResult r;
    std::string path = cache_entry_path(dir, key);
    std::error_code ec;
    if (!fs::exists(path, ec)) return r;
    try {
        std::map<std::string, std::string> kv;
        EncodedTexture t = read_ktx2(path, &kv);
        auto sum = kv.find("voltex.checksum");
        char expect[17];
        std::snprintf(expect, sizeof expect, "%016llx",
                      static_cast<unsigned long long>(fnv1a64(t.bytes.data(), t.bytes.size())));
        if (sum == kv.end() || sum->second != expect) {
            r.problem = path + ": cache entry checksum does not match its data; rebuilding it";
        } else if (t.encoding != e || t.dims != dims) {
            r.problem = path + ": cache entry has another encoding or size; rebuilding it";
        } else {
            r.texture = std::move(t);
        }
    } catch (const Error& err) {
        r.problem = std::string(err.what()) + "; rebuilding the cache entry";
    }
    return r;
}

void cache_store(const std::string& dir, const std::string& key, const EncodedTexture& t) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw file_error(dir, "cannot create the cache folder: " + ec.message());
    char sum[17];
    std::snprintf(sum, sizeof sum, "%016llx",
                  static_cast<unsigned long long>(fnv1a64(t.bytes.data(), t.bytes.size())));
    write_ktx2(t, cache_entry_path(dir, key), {{"voltex.checksum", sum}, {"voltex.cache_key", key}});
}

}  // namespace voltex
