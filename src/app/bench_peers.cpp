// voltex bench render --peers: the scene's first volume rendered by voltex (rgba8, the scalars
// r8 and bc4, bc3) and by VTK's fixed-point CPU ray caster and GPU ray caster (scripts/vtk_peer.py),
// same TF (opacity per the same unit distance), camera, image size and sample distance, every
// renderer's frames interleaved in one orbit; each first frame's PSNR against voltex's CPU
// reference says the views match. Once with the TF as given, once with its opacity x0.1,
// where few rays stop early.
#include "app/bench_peers.h"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>

#include <glm/gtc/matrix_transform.hpp>

#include "app/bench_support.h"
#include "app/vtk_peer.h"
#include "scene/gpu_scene.h"
#include "scene/scene_reference.h"
#include "util/image_compare.h"
#include "util/png_io.h"

namespace voltex {
namespace {

// The TF in the scalars' own units, as VTK takes it.
nlohmann::json tf_in_data_units(const TransferFunction& tf, ValueRange range, double opacity_scale) {
    auto x_of = [&](double x) {
        return tf.space == TransferFunction::Space::Data ? x : range.min + x * (double(range.max) - range.min);
    };
    nlohmann::json color = nlohmann::json::array(), opacity = nlohmann::json::array();
    for (const auto& c : tf.color) color.push_back({x_of(c[0]), c[1], c[2], c[3]});
    for (const auto& o : tf.opacity) opacity.push_back({x_of(o[0]), o[1] * opacity_scale});
    return {{"color", color}, {"opacity", opacity}};
}

// World position of voxel centre (i, j, k): the unit cube's corners are the voxels' outer faces.
glm::dmat4 index_to_world(const PreparedVolume& v) {
    const glm::dvec3 d(v.dims[0], v.dims[1], v.dims[2]);
    return v.box.unit_to_world * glm::translate(glm::dmat4(1.0), 0.5 / d) * glm::scale(glm::dmat4(1.0), 1.0 / d);
}

struct Contender {
    std::string name;
    PreparedScene scene;  // voltex only
    GpuScene gpu;
    std::unique_ptr<Renderer> renderer;
    std::string vtk;  // VTK renderer name; empty for voltex
    std::vector<double> ms;
    ImageDiff vs_reference;
    bool post = false;  // classifies each sample (compared with that reference)
};

}  // namespace

std::string bench_peers(VulkanContext& ctx, const PreparedScene& base, WorkerPool& pool, uint32_t frames,
                        const std::string& out_prefix, const std::string& work_dir) {
    const PreparedVolume& v0 = base.volumes.at(0);
    if (!v0.editable()) throw Error("--peers: " + v0.spec.path + " has no scalars to give VTK (a KTX2 texture)");
    if (base.volumes.size() > 1)
        std::cout << "\n--peers: VTK renders the scene's first volume only (" << v0.spec.path << ")\n";
    // The scalars once, for every VTK job.
    const std::string raw = work_dir + "/peer-volume.f32";
    {
        const std::vector<float> values = values_of(v0.scalars);  // VTK's script reads floats
        std::ofstream o(raw, std::ios::binary);
        o.write(reinterpret_cast<const char*>(values.data()), std::streamsize(values.size() * sizeof(float)));
        if (!o) throw Error("--peers: cannot write " + raw);
    }
    std::ostringstream csv;
    const RenderSpec& r = base.scene.render;
    const double step = r.spacing * base.delta0;
    for (double scale : {1.0, 0.1}) {
        // voltex's encodings of the volume with this TF: pre-classified rgba8 and bc3, the
        // scalar r8 and bc4 (the default without shading).
        std::vector<Contender> who;
        who.reserve(6);  // `s` below refers into it
        TransferFunction tf = v0.textures.tf;
        for (auto& o : tf.opacity) o[1] = float(o[1] * scale);
        for (Encoding e : {Encoding::Rgba8, Encoding::R8, Encoding::Bc4, Encoding::Bc3}) {
            Contender c;
            c.name = std::string("voltex ") + encoding_name(e);
            c.post = is_scalar(e);
            c.scene = base;
            c.scene.volumes.resize(1);
            c.scene.volumes[0].textures.tf = tf;
            reencode(c.scene.volumes[0], e, c.scene.volumes[0].spec.quality, pool);
            update_bounds(c.scene);
            c.gpu = upload_scene(ctx, c.scene);
            c.renderer = std::make_unique<Renderer>(
                ctx, TargetDesc{r.width, r.height, target_format(ctx, c.scene).format, r.background});
            c.renderer->set_modes(render_modes(c.scene));
            write_preintegration(ctx, c.gpu, c.scene, step, pool);
            c.renderer->set_scene(draw_volumes(c.scene, c.gpu), draw_boxes(c.scene, c.gpu));
            who.push_back(std::move(c));
        }
        const PreparedScene& s = who[0].scene;
        nlohmann::json job = {{"volume",
                               {{"path", raw},
                                {"dims", {v0.dims[0], v0.dims[1], v0.dims[2]}},
                                {"type", "float32"},
                                {"index_to_world", std::vector<double>(16)}}},
                              {"tf", tf_in_data_units(v0.textures.tf, v0.range, scale)},
                              {"opacity_unit_distance", s.delta0},
                              {"width", r.width},
                              {"height", r.height},
                              {"background", {r.background.r, r.background.g, r.background.b}},
                              {"sample_distance", step},
                              {"threads", pool.thread_count()},
                              {"renderers", {"fixed-point", "gpu"}}};
        const glm::dmat4 m = index_to_world(s.volumes[0]);
        for (int c = 0; c < 4; ++c)
            for (int k = 0; k < 4; ++k) job["volume"]["index_to_world"][4 * c + k] = m[c][k];
        VtkPeer peer(job, work_dir + "/vtk_peer.log");
        for (const char* name : {"fixed-point", "gpu"}) {
            Contender c;
            c.name = std::string("VTK ") + name;
            c.vtk = name;
            c.post = true;
            who.push_back(std::move(c));
        }
        if (scale == 1.0)
            std::cout << "\npeers: VTK " << peer.hello().value("vtk", "?") << " ("
                      << peer.hello().value("opengl", nlohmann::json()).dump() << "), " << pool.thread_count()
                      << " threads\n";
        std::cout << "\nvoltex against VTK, TF opacity x" << scale << ", " << r.width << "x" << r.height
                  << ", sample distance " << r.spacing << " voxel, " << frames << "-frame orbit, interleaved:\n";

        const std::string label = scale == 1.0 ? "" : " x0.1";
        // Two truths: pre-classified textures (rgba8, bc3) against the TF at the voxels,
        // interpolated; the scalar r8 and bc4 and VTK (all classify each sample) against the TF at
        // each interpolated sample.
        ReferenceImage pre, post;
        for (uint32_t f = 0; f <= frames; ++f) {
            const CameraParams cp = orbit_frame(s.scene.camera, f, frames);
            const Camera cam = make_orbit_camera(cp, s.centre, s.radius, r.width, r.height);
            if (f == 1) {
                pre = render_scene_reference(who[0].scene, cam, 0.25, pool);
                post = render_scene_reference(who[1].scene, cam, 0.25, pool);
            }
            for (Contender& c : who) {
                const bool keep = f == 1;
                const std::string png = with_suffix(out_prefix, (c.vtk.empty() ? c.name.substr(7) : "vtk-" + c.vtk) +
                                                                    (scale == 1.0 ? "" : "-x0.1"));
                double ms;
                if (c.vtk.empty()) {
                    FrameInfo info = c.renderer->render(cam, s.centre, step, s.delta0);
                    ms = info.geometry_ms + info.gpu_ms;
                    if (keep) {
                        Rgba8Image pic = c.renderer->read_back();
                        write_png_rgba8(png, pic);
                        c.vs_reference = compare_with_reference(pic, c.post ? post : pre);
                    }
                } else {
                    ms = peer.frame(c.vtk, cam, cp.fov_deg, keep ? png : "");
                    if (keep) c.vs_reference = compare_with_reference(read_png_rgba8(png), post);
                }
                if (f == 0) continue;  // warm-up: pipelines, shader compiles, uploads
                c.ms.push_back(ms);
                csv << c.name << label << "," << f << "," << cp.azimuth_deg << "," << ms << ",,,\n";
            }
        }
        auto vtk_median = [&who](const char* name) {
            for (const Contender& c : who)
                if (c.vtk == name) return median(c.ms);
            return 0.0;
        };
        const double vtk_fixed = vtk_median("fixed-point"), vtk_gpu = vtk_median("gpu");
        std::cout << "  renderer            median ms   / VTK GPU   / VTK fixed-point   PSNR vs reference (dB)  reference\n";
        for (const Contender& c : who) {
            char line[200];
            std::snprintf(line, sizeof line, "  %-18s %10.1f %11.2f %17.2f %14.2f           %s\n", c.name.c_str(),
                          median(c.ms), median(c.ms) / vtk_gpu, median(c.ms) / vtk_fixed, c.vs_reference.psnr,
                          c.vtk.empty() && !c.post ? "TF at the voxels" : "TF at each sample");
            std::cout << line;
        }
    }
    return csv.str();
}

}  // namespace voltex
