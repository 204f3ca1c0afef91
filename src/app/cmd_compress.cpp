// voltex compress VOLUME --tf TF [--encoding E] [--quality Q] [--raw-* ...] -o out.ktx2
// Encodes one volume into a KTX2 file that scenes can load directly: classified (rgba8,
// bc3) or its scalars over the TF's window (r8, r16, bc4, bc3-gradient).
#include <chrono>
#include <cstdio>
#include <map>
#include <iostream>

#include "app/cli_args.h"
#include "app/commands.h"
#include "app/scene_options.h"
#include "codec/ktx2.h"
#include "scene/prepared_scene.h"

namespace voltex {

int cmd_compress(const CommandArgs& argv) {
    Args args(argv, {"--quiet"});
    auto pos = args.positionals();
    if (pos.size() != 1) throw Error("compress: give exactly one VOLUME file");
    auto out = args.value("-o");
    if (!out) throw Error("compress: -o out.ktx2 is required");
    if (!args.value("--tf")) throw Error("compress: --tf is required (a preset name or a JSON file)");
    // Route the file through the shared options so raw options, TF, encoding and quality
    // mean exactly what they mean for render.
    CommandArgs as_scene = {"--volume", pos[0]};
    for (const auto& a : argv)
        if (a != pos[0]) as_scene.push_back(a);
    Args sargs(as_scene, {"--quiet"});
    Scene scene = scene_from_args(sargs);
    sargs.value("-o");
    bool quiet = sargs.flag("--quiet");
    sargs.finish();

    WorkerPool pool(scene.render.threads);
    PrepareOptions po;
    po.max_image_dim = 1u << 30;  // one image: the file holds the whole volume
    auto t0 = std::chrono::steady_clock::now();
    PreparedScene s = prepare_scene(scene, pool, po);
    const PreparedVolume& v = s.volumes.at(0);
    const VolumeTextures& t = v.textures;
    if (t.bricks.empty()) throw Error(pos[0] + ": every voxel is transparent under this TF; nothing to compress");
    const EncodedTexture& tex = t.bricks[0].texture;
    char spacing[128], window[96], range[96];
    std::snprintf(spacing, sizeof spacing, "%.17g,%.17g,%.17g", v.spacing[0] * v.spec.scale[0],
                  v.spacing[1] * v.spec.scale[1], v.spacing[2] * v.spec.scale[2]);
    std::map<std::string, std::string> kv = {{"voltex.source", pos[0]},
                                             {"voltex.tf", t.tf.name},
                                             {"voltex.tf_json", transfer_function_to_json(t.tf)},
                                             {"voltex.quality", quality_name(t.quality)},
                                             {"voltex.spacing", spacing}};
    if (is_scalar(t.encoding)) {
        // The scene's TF applies to a scalar texture; it needs the values the texels span.
        std::snprintf(window, sizeof window, "%.17g,%.17g", t.window.lo, t.window.hi);
        std::snprintf(range, sizeof range, "%.17g,%.17g", double(v.range.min), double(v.range.max));
        kv["voltex.window"] = window;
        kv["voltex.range"] = range;
        if (has_gradient(t.encoding)) kv["voltex.gradient_scale"] = std::to_string(t.gradient_scale);
    }
    write_ktx2(tex, *out, kv);
    double s_total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!quiet)
        std::cout << *out << ": " << tex.dims[0] << "x" << tex.dims[1] << "x" << tex.dims[2] << " "
                  << encoding_name(tex.encoding) << ", " << tex.bytes.size() << " bytes of texture, encoded in "
                  << t.encode_ms << " ms (" << s_total << " s in all)\n";
    return 0;
}

}  // namespace voltex
