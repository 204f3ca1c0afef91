#include "app/tradeoff_sweep.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>

#include "app/bench_support.h"
#include "scene/gpu_scene.h"
#include "scene/scene_reference.h"
#include "util/png_io.h"

namespace voltex {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::string label(const TradeoffConfig& c) {
    char b[160];
    // "preint/N" where N is not the default steps a slice.
    const std::string preint = !c.preintegrated                             ? ""
                               : c.steps == RenderSpec{}.steps_per_slice ? " preint"
                                                                         : " preint/" + std::to_string(c.steps);
    std::snprintf(b, sizeof b, "%s%s%s%s s%.3g %s", encoding_name(c.encoding),
                  is_block_encoded(c.encoding) ? (std::string("/") + quality_name(c.quality)).c_str() : "",
                  preint.c_str(), c.shading ? " shaded" : "", c.spacing, framebuffer_name(c.framebuffer));
    return b;
}

// Which truth a point is measured against: the classified voxels (pre-classified
// encodings), or the scalars through the TF, shaded or not.
enum class Truth { Classified, Scalar, ScalarShaded };
Truth truth_of(const TradeoffConfig& c) {
    if (!is_scalar(c.encoding)) return Truth::Classified;
    return c.shading ? Truth::ScalarShaded : Truth::Scalar;
}

}  // namespace

std::vector<std::pair<std::string, TradeoffConfig>> default_sweep(FramebufferFormat target) {
    std::vector<std::pair<std::string, TradeoffConfig>> s;
    auto add = [&](const std::string& axis, TradeoffConfig c) {
        for (auto& [a, existing] : s)
            if (existing == c) return;  // each configuration is measured once
        s.push_back({axis, c});
    };
    const auto B = Bc3Quality::Balanced;
    for (Bc3Quality q : {Bc3Quality::Fast, Bc3Quality::Balanced, Bc3Quality::Best})
        add("quality", {Encoding::Bc3, q, 0.5, target});
    for (Encoding e : kAllEncodings)
        add("encoding", {e, B, 0.5, target, is_scalar(e), e == Encoding::Bc3Gradient});
    for (Encoding e : {Encoding::Rgba8, Encoding::Bc3})
        for (double sp : {2.0, 1.0, 0.5, 0.25, 0.125}) add("spacing x encoding", {e, B, sp, target});
    for (bool pre : {false, true})
        for (double sp : {2.0, 1.0, 0.5, 0.25}) add("spacing x preintegration", {Encoding::Bc4, B, sp, target, pre});
    for (double sp : {2.0, 0.5})
        for (uint32_t steps : {1u, 2u, 4u, 8u})
            add("steps per slice", {Encoding::Bc4, B, sp, target, true, false, steps});
    for (Encoding e : {Encoding::Bc4, Encoding::R16, Encoding::Bc3Gradient})
        for (bool sh : {false, true}) add("shading", {e, B, 0.5, target, true, sh});
    for (double sp : {0.5, 0.125})
        for (FramebufferFormat f : {FramebufferFormat::Rgba8, FramebufferFormat::Rgba16f, FramebufferFormat::Rgba32f})
            add("framebuffer x spacing", {Encoding::Bc3, B, sp, f});
    return s;
}

std::vector<TradeoffPoint> run_sweep(VulkanContext& ctx, PreparedScene scene, const std::string& dataset,
                                     const std::vector<std::pair<std::string, TradeoffConfig>>& sweep,
                                     const SweepOptions& options, WorkerPool& pool) {
    const RenderSpec base = scene.scene.render;
    const Camera cam = scene_camera(scene);

    // The truths, each made the first time a point needs it: the classified (unencoded)
    // voxels, or the scalars through the TF, marched finely in double precision.
    std::map<Truth, std::vector<float>> truths;
    auto truth = [&](const TradeoffConfig& cfg) -> const std::vector<float>& {
        Truth t = truth_of(cfg);
        if (auto it = truths.find(t); it != truths.end()) return it->second;
        auto t0 = std::chrono::steady_clock::now();
        PreparedScene s = scene;
        s.scene.render.shading.enabled = t == Truth::ScalarShaded;
        if (t != Truth::Classified)
            for (auto& v : s.volumes) v.textures.encoding = Encoding::Bc4;  // any scalar encoding: the truth is the same
        ReferenceImage ref = render_scene_reference(s, cam, options.reference_step, pool);
        std::vector<float> rgb(ref.rgb.begin(), ref.rgb.end());
        const char* names[] = {"classified voxels", "scalars", "scalars, shaded"};
        std::cerr << dataset << ": reference of the " << names[int(t)] << " (step " << options.reference_step
                  << " voxel) in " << ms_since(t0) / 1000 << " s\n";
        if (!options.image_dir.empty())
            write_png_rgba8(options.image_dir + "/" + dataset + "-reference-" + std::to_string(int(t)) + ".png",
                            rgba8_from_rgb(rgb, ref.width, ref.height));
        return truths[t] = std::move(rgb);
    };

    std::vector<TradeoffPoint> points;
    std::map<std::pair<Encoding, Bc3Quality>, double> encode_ms;
    std::pair<Encoding, Bc3Quality> current{Encoding::Rgba8, Bc3Quality::Balanced};
    bool have_current = false;
    for (const auto& [axis, cfg] : sweep) {
        // Encode (timed) when the encoding changes; the textures are reused across spacings,
        // targets and modes.
        auto key = std::make_pair(cfg.encoding, is_block_encoded(cfg.encoding) ? cfg.quality : Bc3Quality::Balanced);
        if (!have_current || current != key) {
            std::vector<double> times;
            for (int r = 0; r < std::max(1, options.encode_repeats); ++r) {
                auto te = std::chrono::steady_clock::now();
                for (auto& v : scene.volumes) reencode(v, key.first, key.second, pool);
                times.push_back(ms_since(te));
            }
            if (!encode_ms.count(key)) encode_ms[key] = median(times);
            current = key, have_current = true;
        }
        const std::vector<float>& ref_rgb = truth(cfg);
        scene.scene.render = base;
        scene.scene.render.spacing = cfg.spacing;
        scene.scene.render.framebuffer = cfg.framebuffer;
        scene.scene.render.preintegrated = cfg.preintegrated;
        scene.scene.render.steps_per_slice = cfg.steps;
        scene.scene.render.shading.enabled = cfg.shading;

        TradeoffPoint p;
        p.dataset = dataset;
        p.axis = axis;
        p.config = cfg;
        p.encode_ms = encode_ms[key];
        GpuScene gpu = upload_scene(ctx, scene);
        const double step = cfg.spacing * scene.delta0;
        if (cfg.preintegrated) write_preintegration(ctx, gpu, scene, step, pool);
        Renderer renderer(ctx, {base.width, base.height, cfg.framebuffer, base.background});
        renderer.set_modes(render_modes(scene.scene.render));
        renderer.set_scene(draw_volumes(scene, gpu), draw_boxes(scene, gpu));
        std::vector<double> frame;
        for (int f = 0; f <= options.frames; ++f) {
            FrameInfo info = renderer.render(cam, scene.centre, step, scene.delta0);
            if (f > 0) frame.push_back(info.geometry_ms + info.gpu_ms);  // first is a warm-up
            p.slices = info.planes;
        }
        p.frame_ms = median(frame);
        p.device_bytes = ctx.ledger().total(MemoryKind::VolumeTexture) + ctx.ledger().total(MemoryKind::RenderTarget);
        Rgba8Image img = renderer.read_back();
        p.error = compare_images(rgb_from_rgba8(img), ref_rgb, img.width, img.height);
        p.colour = colour_error(rgb_from_rgba8(img), ref_rgb, base.background);
        if (!options.image_dir.empty()) {
            std::string name = label(cfg);
            std::replace(name.begin(), name.end(), ' ', '_');
            std::replace(name.begin(), name.end(), '/', '-');
            write_png_rgba8(options.image_dir + "/" + dataset + "-" + name + ".png", img);
        }
        std::cerr << "  " << label(cfg) << ": " << p.frame_ms << " ms, PSNR " << p.error.psnr << " dB, bias "
                  << p.colour.bias[0] << "/" << p.colour.bias[1] << "/" << p.colour.bias[2] << "\n";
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
    std::snprintf(line, sizeof line, "%-10s %-24s %-40s %9s %9s %7s %8s %8s %7s %6s %17s %6s %s\n", "dataset",
                  "axis", "setting", "encode ms", "frame ms", "slices", "MiB", "PSNR", "max", "SSIM", "bias r/g/b",
                  "chroma", "pareto(t,m)");
    o << line;
    for (const auto& p : points) {
        char bias[64];
        std::snprintf(bias, sizeof bias, "%.2f/%.2f/%.2f", p.colour.bias[0], p.colour.bias[1], p.colour.bias[2]);
        std::snprintf(line, sizeof line, "%-10s %-24s %-40s %9.1f %9.1f %7u %8.1f %8.2f %7.1f %6.4f %17s %6.2f %s%s\n",
                      p.dataset.c_str(), p.axis.c_str(), label(p.config).c_str(), p.encode_ms, p.frame_ms, p.slices,
                      double(p.device_bytes) / double(1 << 20), p.error.psnr, p.error.max_abs, p.error.ssim, bias,
                      std::max(p.colour.chroma_gr, p.colour.chroma_gb), p.pareto_time ? "T" : "-",
                      p.pareto_memory ? "M" : "-");
        o << line;
    }
    return o.str();
}

std::string tradeoff_csv(const std::vector<TradeoffPoint>& points) {
    std::ostringstream o;
    o << "dataset,axis,encoding,quality,spacing,framebuffer,encode_ms,frame_ms,slices,device_bytes,rmse,psnr,max_abs,"
         "ssim,pareto_time,pareto_memory,preintegrated,shading,bias_r,bias_g,bias_b,chroma_gr,chroma_gb,steps_per_slice\n";
    for (const auto& p : points)
        o << p.dataset << "," << p.axis << "," << encoding_name(p.config.encoding) << ","
          << quality_name(p.config.quality) << "," << p.config.spacing << "," << framebuffer_name(p.config.framebuffer)
          << "," << p.encode_ms << "," << p.frame_ms << "," << p.slices << "," << p.device_bytes << ","
          << p.error.rmse << "," << p.error.psnr << "," << p.error.max_abs << "," << p.error.ssim << ","
          << p.pareto_time << "," << p.pareto_memory << "," << p.config.preintegrated << "," << p.config.shading << ","
          << p.colour.bias[0] << "," << p.colour.bias[1] << "," << p.colour.bias[2] << "," << p.colour.chroma_gr << ","
          << p.colour.chroma_gb << "," << steps_per_slice_at(p.config.steps, p.config.spacing) << "\n";
    return o.str();
}

}  // namespace voltex
