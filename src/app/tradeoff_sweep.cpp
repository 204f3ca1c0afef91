#include "app/tradeoff_sweep.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>

#include "app/bench_support.h"
#include "render/reference_renderer.h"
#include "scene/gpu_scene.h"
#include "util/png_io.h"

namespace voltex {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::string label(const TradeoffConfig& c) {
    char b[128];
    std::snprintf(b, sizeof b, "%s%s s%.3g %s", encoding_name(c.encoding),
                  c.encoding == Encoding::Bc3 ? (std::string("/") + quality_name(c.quality)).c_str() : "",
                  c.spacing, framebuffer_name(c.framebuffer));
    return b;
}

}  // namespace

std::vector<std::pair<std::string, TradeoffConfig>> default_sweep() {
    std::vector<std::pair<std::string, TradeoffConfig>> s;
    auto add = [&](const std::string& axis, TradeoffConfig c) {
        for (auto& [a, existing] : s)
            if (existing == c) return;  // each configuration is measured once
        s.push_back({axis, c});
    };
    for (Bc3Quality q : {Bc3Quality::Fast, Bc3Quality::Balanced, Bc3Quality::Best})
        add("quality", {Encoding::Bc3, q, 0.5, FramebufferFormat::Rgba16f});
    add("encoding", {Encoding::Rgba8, Bc3Quality::Balanced, 0.5, FramebufferFormat::Rgba16f});
    for (Encoding e : {Encoding::Rgba8, Encoding::Bc3})
        for (double sp : {2.0, 1.0, 0.5, 0.25, 0.125})
            add("spacing x encoding", {e, Bc3Quality::Balanced, sp, FramebufferFormat::Rgba16f});
    for (double sp : {0.5, 0.125})
        for (FramebufferFormat f : {FramebufferFormat::Rgba8, FramebufferFormat::Rgba16f, FramebufferFormat::Rgba32f})
            add("framebuffer x spacing", {Encoding::Bc3, Bc3Quality::Balanced, sp, f});
    return s;
}

std::vector<TradeoffPoint> run_sweep(VulkanContext& ctx, PreparedScene scene, const std::string& dataset,
                                     const std::vector<std::pair<std::string, TradeoffConfig>>& sweep,
                                     const SweepOptions& options, WorkerPool& pool) {
    const RenderSpec base = scene.scene.render;
    const Camera cam = scene_camera(scene);

    // The truth: the classified (unencoded) voxels, marched finely in double precision.
    auto t0 = std::chrono::steady_clock::now();
    std::vector<ReferenceBox> boxes;
    for (const auto& v : scene.volumes) boxes.push_back({&v.rgba, v.box});
    ReferenceImage ref = render_reference(boxes, cam, options.reference_step * scene.delta0, scene.delta0,
                                          glm::dvec3(base.background), pool);
    std::vector<float> ref_rgb(ref.rgb.begin(), ref.rgb.end());
    std::cerr << dataset << ": reference (step " << options.reference_step << " voxel) in " << ms_since(t0) / 1000
              << " s\n";
    if (!options.image_dir.empty())
        write_png_rgba8(options.image_dir + "/" + dataset + "-reference.png",
                        rgba8_from_rgb(ref_rgb, ref.width, ref.height));

    std::vector<TradeoffPoint> points;
    std::map<std::pair<Encoding, Bc3Quality>, double> encode_ms;
    for (const auto& [axis, cfg] : sweep) {
        // Encode (timed) when the encoding changes; the textures are reused across spacings
        // and targets.
        auto key = std::make_pair(cfg.encoding, cfg.encoding == Encoding::Bc3 ? cfg.quality : Bc3Quality::Balanced);
        bool current = !scene.volumes.empty() && scene.volumes[0].spec.encoding == key.first &&
                       scene.volumes[0].spec.quality == key.second && encode_ms.count(key);
        if (!current) {
            std::vector<double> times;
            for (int r = 0; r < std::max(1, options.encode_repeats); ++r) {
                auto te = std::chrono::steady_clock::now();
                for (auto& v : scene.volumes) reencode(v, key.first, key.second, pool);
                times.push_back(ms_since(te));
            }
            encode_ms[key] = median(times);
        }
        scene.scene.render = base;
        scene.scene.render.spacing = cfg.spacing;
        scene.scene.render.framebuffer = cfg.framebuffer;

        TradeoffPoint p;
        p.dataset = dataset;
        p.axis = axis;
        p.config = cfg;
        p.encode_ms = encode_ms[key];
        GpuScene gpu = upload_scene(ctx, scene);
        Renderer renderer(ctx, {base.width, base.height, cfg.framebuffer, base.background});
        renderer.set_boxes(gpu.boxes);
        std::vector<double> frame;
        for (int f = 0; f <= options.frames; ++f) {
            FrameInfo info = renderer.render(cam, scene.centre, cfg.spacing * scene.delta0, scene.delta0);
            if (f > 0) frame.push_back(info.geometry_ms + info.gpu_ms);  // first is a warm-up
            p.slices = info.planes;
        }
        p.frame_ms = median(frame);
        p.device_bytes = ctx.ledger().total(MemoryKind::VolumeTexture) + ctx.ledger().total(MemoryKind::RenderTarget);
        Rgba8Image img = renderer.read_back();
        p.error = compare_images(rgb_from_rgba8(img), ref_rgb, img.width, img.height);
        if (!options.image_dir.empty()) {
            std::string name = label(cfg);
            std::replace(name.begin(), name.end(), ' ', '_');
            std::replace(name.begin(), name.end(), '/', '-');
            write_png_rgba8(options.image_dir + "/" + dataset + "-" + name + ".png", img);
        }
        std::cerr << "  " << label(cfg) << ": " << p.frame_ms << " ms, PSNR " << p.error.psnr << " dB\n";
        points.push_back(p);
    }
    return points;
}

void mark_pareto(std::vector<TradeoffPoint>& points) {
    for (auto& p : points) {
        p.pareto_time = p.pareto_memory = true;
        for (const auto& q : points) {
            if (q.dataset != p.dataset || &q == &p) continue;
            bool better_err = q.error.psnr >= p.error.psnr;
            if (better_err && q.frame_ms <= p.frame_ms && (q.error.psnr > p.error.psnr || q.frame_ms < p.frame_ms))
                p.pareto_time = false;
            if (better_err && q.device_bytes <= p.device_bytes &&
                (q.error.psnr > p.error.psnr || q.device_bytes < p.device_bytes))
                p.pareto_memory = false;
        }
    }
}

std::string tradeoff_table(const std::vector<TradeoffPoint>& points) {
    std::ostringstream o;
    char line[512];
    std::snprintf(line, sizeof line, "%-10s %-22s %-30s %9s %9s %7s %10s %8s %8s %7s %6s %s\n", "dataset", "axis",
                  "setting", "encode ms", "frame ms", "slices", "MiB", "RMSE", "PSNR", "max", "SSIM", "pareto(t,m)");
    o << line;
    for (const auto& p : points) {
        std::snprintf(line, sizeof line, "%-10s %-22s %-30s %9.1f %9.1f %7u %10.1f %8.3f %8.2f %7.1f %6.4f %s%s\n",
                      p.dataset.c_str(), p.axis.c_str(), label(p.config).c_str(), p.encode_ms, p.frame_ms, p.slices,
                      double(p.device_bytes) / double(1 << 20), p.error.rmse, p.error.psnr, p.error.max_abs,
                      p.error.ssim, p.pareto_time ? "T" : "-", p.pareto_memory ? "M" : "-");
        o << line;
    }
    return o.str();
}

std::string tradeoff_csv(const std::vector<TradeoffPoint>& points) {
    std::ostringstream o;
    o << "dataset,axis,encoding,quality,spacing,framebuffer,encode_ms,frame_ms,slices,device_bytes,rmse,psnr,max_abs,"
         "ssim,pareto_time,pareto_memory\n";
    for (const auto& p : points)
        o << p.dataset << "," << p.axis << "," << encoding_name(p.config.encoding) << ","
          << quality_name(p.config.quality) << "," << p.config.spacing << "," << framebuffer_name(p.config.framebuffer)
          << "," << p.encode_ms << "," << p.frame_ms << "," << p.slices << "," << p.device_bytes << ","
          << p.error.rmse << "," << p.error.psnr << "," << p.error.max_abs << "," << p.error.ssim << ","
          << p.pareto_time << "," << p.pareto_memory << "\n";
    return o.str();
}

}  // namespace voltex
