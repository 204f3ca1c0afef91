#include "scene/memory_report.h"

#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include "gpu/gpu_resources.h"
#include "gpu/texture_upload.h"
#include "scene/gpu_scene.h"

namespace voltex {
namespace {

Encoding encoding_for(const std::string& name) {
    if (auto e = parse_encoding(name)) return *e;
    throw Error("--encoding: unknown encoding '" + name + "' (" + encoding_names() + ")");
}

std::string dims_string(const std::array<uint32_t, 3>& d) {
    return std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]);
}

}  // namespace

MemoryReport memory_report(VulkanContext& ctx, const PreparedScene& scene,
                           const std::vector<std::string>& encodings) {
    MemoryReport r;
    r.device = ctx.device_name();
    r.heap = ctx.device_heap_bytes();
    r.budget = scene.scene.render.budget;
    for (const auto& v : scene.volumes) {
        std::size_t empty = 0;
        for (const auto& p : v.textures.plan) empty += p.empty ? 1 : 0;
        r.volumes.push_back({v.spec.path, v.textures.plan.size(), empty});
    }
    ImageDesc target;
    target.format = vk_format(target_format(ctx, scene).format);
    target.extent = {scene.scene.render.width, scene.scene.render.height, 1};
    target.usage = kRenderTargetUsage;
    const uint64_t target_bytes = image_requirements(ctx, target).size + mask_bytes(ctx, scene.scene.render);

    std::optional<uint64_t> rgba8_total;
    for (const std::string& name : encodings) {
        const Encoding enc = encoding_for(name);
        EncodingCost e;
        e.name = name;
        e.renderable = true;
        e.target = target_bytes;
        for (std::size_t vi = 0; vi < scene.volumes.size(); ++vi) {
            uint64_t vol = 0;
            const auto& plan = scene.volumes[vi].textures.plan;
            for (std::size_t b = 0; b < plan.size(); ++b) {
                if (plan[b].empty) continue;  // nothing is uploaded that the scene cannot show
                uint64_t bytes = image_requirements(ctx, volume_image_desc(enc, plan[b].image_dims)).size;
                e.images.push_back({vi, b, plan[b].image_dims, bytes});
                vol += bytes;
            }
            e.per_volume.push_back(vol);
            e.textures += vol;
        }
        e.total = e.textures + e.target;
        e.fits_budget = !r.budget || e.total <= *r.budget;
        e.fits_heap = e.total <= r.heap;
        if (name == "rgba8") rgba8_total = e.textures;
        r.encodings.push_back(std::move(e));
    }
    if (!rgba8_total) {  // ratios are to RGBA8 even when it was not asked for
        uint64_t t = 0;
        for (const auto& v : scene.volumes)
            for (const auto& p : v.textures.plan)
                if (!p.empty) t += image_requirements(ctx, volume_image_desc(Encoding::Rgba8, p.image_dims)).size;
        rgba8_total = t;
    }
    for (auto& e : r.encodings) e.ratio_to_rgba8 = *rgba8_total ? double(e.textures) / double(*rgba8_total) : 0;
    return r;
}

std::string memory_report_text(const MemoryReport& r, bool per_image) {
    std::ostringstream o;
    char line[256];
    o << "device: " << r.device << ", heap " << format_bytes(r.heap);
    if (r.budget) o << ", budget " << format_bytes(*r.budget);
    o << "\n";
    for (std::size_t i = 0; i < r.volumes.size(); ++i)
        o << "volume " << i << ": " << r.volumes[i].path << " (" << r.volumes[i].bricks << " brick(s), "
          << r.volumes[i].skipped_empty << " empty and skipped)\n";
    o << "\n";
    std::snprintf(line, sizeof line, "%-8s %-7s %16s %14s %16s %9s  %s\n", "encoding", "volume", "textures (B)",
                  "target (B)", "total (B)", "x RGBA8", "fits");
    o << line;
    for (const auto& e : r.encodings) {
        for (std::size_t v = 0; v < e.per_volume.size(); ++v) {
            std::snprintf(line, sizeof line, "%-8s %-7zu %16llu\n", e.name.c_str(), v,
                          static_cast<unsigned long long>(e.per_volume[v]));
            o << line;
        }
        std::string fits = std::string(e.fits_budget ? (r.budget ? "budget: yes" : "budget: -") : "budget: NO") +
                           (e.fits_heap ? ", heap: yes" : ", heap: NO");
        if (!e.renderable) fits += " (baseline: scalar texture, TF in shader)";
        std::snprintf(line, sizeof line, "%-8s %-7s %16llu %14llu %16llu %9.3f  %s\n", e.name.c_str(), "all",
                      static_cast<unsigned long long>(e.textures), static_cast<unsigned long long>(e.target),
                      static_cast<unsigned long long>(e.total), e.ratio_to_rgba8, fits.c_str());
        o << line;
        if (per_image)
            for (const auto& im : e.images) {
                std::snprintf(line, sizeof line, "    %-6s volume %zu brick %-4zu %-14s %14llu\n", e.name.c_str(),
                              im.volume, im.brick, dims_string(im.dims).c_str(),
                              static_cast<unsigned long long>(im.bytes));
                o << line;
            }
    }
    return o.str();
}

std::string memory_report_json(const MemoryReport& r) {
    nlohmann::json j;
    j["device"] = r.device;
    j["heap_bytes"] = r.heap;
    j["budget_bytes"] = r.budget ? nlohmann::json(*r.budget) : nlohmann::json(nullptr);
    for (const auto& v : r.volumes)
        j["volumes"].push_back({{"path", v.path}, {"bricks", v.bricks}, {"skipped_empty", v.skipped_empty}});
    for (const auto& e : r.encodings) {
        nlohmann::json je = {{"encoding", e.name},        {"renderable", e.renderable},
                             {"texture_bytes", e.textures}, {"target_bytes", e.target},
                             {"total_bytes", e.total},      {"ratio_to_rgba8", e.ratio_to_rgba8},
                             {"fits_budget", e.fits_budget}, {"fits_heap", e.fits_heap},
                             {"per_volume_bytes", e.per_volume}};
        for (const auto& im : e.images)
            je["images"].push_back({{"volume", im.volume}, {"brick", im.brick}, {"dims", im.dims}, {"bytes", im.bytes}});
        j["encodings"].push_back(je);
    }
    return j.dump(2) + "\n";
}

std::string memory_report_csv(const MemoryReport& r) {
    std::ostringstream o;
    o << "encoding,volume,brick,dims,bytes\n";
    for (const auto& e : r.encodings) {
        for (const auto& im : e.images)
            o << e.name << "," << im.volume << "," << im.brick << "," << dims_string(im.dims) << "," << im.bytes << "\n";
        for (std::size_t v = 0; v < e.per_volume.size(); ++v)
            o << e.name << "," << v << ",all,," << e.per_volume[v] << "\n";
        o << e.name << ",all,target,," << e.target << "\n";
        o << e.name << ",all,total,," << e.total << "\n";
    }
    return o.str();
}

}  // namespace voltex
