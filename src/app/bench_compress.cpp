// voltex bench compress: encoder speed and error on real classified volumes, our three
// qualities against stb_dxt and libsquish (--peers), over thread counts.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <thread>

#include "app/bench_support.h"
#include "app/cli_args.h"
#include "app/commands.h"
#include "app/scene_options.h"
#include "classify/classify.h"
#include "codec/codec_benchmark.h"
#include "render/reference_renderer.h"
#include "scene/gpu_scene.h"
#include "scene/prepared_scene.h"
#include "util/colour_error.h"
#include "util/image_compare.h"
#include "util/assets.h"
#include "util/atomic_file.h"
#include "util/plot_script.h"

namespace voltex {
namespace {

// What a picture made from an encoder's texels shows, against the picture of the exact
// classification (the TF at the voxels in double precision), on one decoder rounding.
struct PictureError {
    double psnr = 0;
    double bias[3] = {0, 0, 0};  // mean signed error per channel over the foreground, /255
    double chroma = 0;           // the larger of mean |d(G-R)| and |d(G-B)|, /255
};

struct Row {
    std::string volume, encoder;
    unsigned threads;
    CodecMeasurement m;
    double speedup = 1;
    bool pictured = false;        // the picture was measured (first thread count, peers)
    PictureError picture[2];      // rounding to nearest, truncating
};

// A benchmark volume: a file and the TF it is shown with (one file may come twice).
struct BenchVolume {
    VolumeSpec spec;
    std::string label;
};

// The default data, every real volume this machine has: the MRI brain, the engine CT and
// the CT head (with ct-bone and, 16-bit CT with a grayscale TF, with grayscale) of
// ../shared/data, its two MRI sequences, and where their Debian packages are installed the
// InVesalius example CT (invesalius-examples, extracted at configure time; Hounsfield units,
// negative values) and VolPack's MRI head (libvolpack1-dev). Missing files are skipped
// with a note.
std::vector<BenchVolume> default_volumes() {
    const std::string data = std::string(VOLTEX_SOURCE_DIR) + "/../shared/data/";
    auto volume = [](std::string path, std::string tf, std::string label) {
        BenchVolume b;
        b.spec.path = std::move(path);
        b.spec.tf = std::move(tf);
        b.label = std::move(label);
        return b;
    };
    std::vector<BenchVolume> v;
    v.push_back(volume("/usr/share/mricron/templates/ch2better.nii.gz", "mri-brain", "MRI brain (mri-brain)"));
    v.push_back(volume(data + "engine.nii.gz", asset_path("tf/engine.json"), "engine CT (engine)"));
    for (const char* tf : {"ct-bone", "grayscale"}) {
        BenchVolume b = volume(data + "CThead_256x256x113_int16be.raw.gz", tf, std::string("CT head (") + tf + ")");
        b.spec.raw = RawOptions{{256, 256, 113}, VoxelType::I16, true, {1, 1, 2}, 0};
        b.spec.rescale_intercept = -1024;
        v.push_back(b);
    }
    v.push_back(volume(data + "stroke_T1.nii.gz", "mr-default", "stroke T1 (mr-default)"));
    v.push_back(volume(data + "stroke_T2.nii.gz", "mr-default", "stroke T2 (mr-default)"));
    for (const char* tf : {"ct-bone", "grayscale"}) {
        BenchVolume b = volume(std::string(VOLTEX_BINARY_DIR) + "/data/invesalius_cranium_256x256x108_int16le.raw", tf,
                               std::string("InVesalius cranium (") + tf + ")");
        b.spec.raw = RawOptions{{256, 256, 108}, VoxelType::I16, false, {0.9570312, 0.9570312, 1.5}, 0};
        v.push_back(b);
    }
    BenchVolume volpack = volume("/usr/share/doc/libvolpack1-dev/examples/brainsmall.den", "mr-default",
                                 "VolPack MRI head (mr-default)");
    volpack.spec.raw = RawOptions{{128, 128, 84}, VoxelType::U8, false, {1, 1, 1}, 62};  // a 62-byte .den header
    v.push_back(volpack);
    std::vector<BenchVolume> present;
    for (BenchVolume& b : v) {
        if (std::filesystem::exists(b.spec.path)) present.push_back(std::move(b));
        else std::cout << "(skipped, not on this machine: " << shown_path(b.spec.path) << ")\n";
    }
    return present;
}

// The picture of `texels` (bc3's straight colour) under the volume's default camera,
// against `truth`: both by the CPU reference renderer at half-voxel steps, so that only the
// texels differ.
PictureError picture_error(const PreparedScene& s, const RgbaVolume& texels, const ReferenceImage& truth,
                           WorkerPool& pool) {
    ReferenceVolume rv;
    rv.rgba = &texels;
    rv.straight = true;
    rv.box = s.volumes[0].box;
    ReferenceSettings rs;
    rs.step = 0.5 * s.delta0;
    rs.delta0 = s.delta0;
    rs.background = glm::dvec3(s.scene.render.background);
    ReferenceImage img = render_reference({rv}, scene_camera(s), rs, pool);
    const std::vector<float> a(img.rgb.begin(), img.rgb.end()), b(truth.rgb.begin(), truth.rgb.end());
    PictureError e;
    e.psnr = compare_images(a, b, img.width, img.height).psnr;
    const ColourError c = colour_error(a, b, s.scene.render.background);
    for (int k = 0; k < 3; ++k) e.bias[k] = c.bias[k];
    e.chroma = std::max(c.chroma_gr, c.chroma_gb);
    return e;
}

ReferenceImage exact_picture(const PreparedScene& s, WorkerPool& pool) {
    const PreparedVolume& v = s.volumes[0];
    ReferenceVolume rv;
    rv.scalars = &v.scalars;
    rv.tf = &v.textures.tf;
    rv.range = v.range;
    rv.classify_at_voxels = true;
    rv.box = v.box;
    ReferenceSettings rs;
    rs.step = 0.5 * s.delta0;
    rs.delta0 = s.delta0;
    rs.background = glm::dvec3(s.scene.render.background);
    return render_reference({rv}, scene_camera(s), rs, pool);
}

double worst_bias(const Row& r) {
    double w = 0;
    for (const PictureError& p : r.picture)
        for (double b : p.bias) w = std::max(w, std::abs(b));
    return w;
}

std::string fmt(double v, int prec = 2) {
    if (std::isinf(v)) return "inf";
    char b[64];
    std::snprintf(b, sizeof b, "%.*f", prec, v);
    return b;
}

// One row per volume and encoder pair: the targets of the encoder (balanced against stb_dxt
// HIGHQUAL at 3x its speed, best against libsquish's cluster fit at 10x, fast at 10x stb
// NORMAL within 2 dB), each quality held under both decoder roundings on the texels (PSNR
// n-c) and on the picture; and each volume's encoders ranked by their picture, the worse of
// the two roundings.
std::string target_report(const std::vector<Row>& rows) {
    std::ostringstream out;
    std::vector<std::string> volumes;
    for (const Row& r : rows)
        if (std::find(volumes.begin(), volumes.end(), r.volume) == volumes.end()) volumes.push_back(r.volume);
    auto find = [&](const std::string& vol, const std::string& enc) -> const Row* {
        for (const Row& r : rows)
            if (r.volume == vol && r.encoder == enc && r.pictured) return &r;
        return nullptr;
    };
    auto worse = [](const Row& r) { return std::min(r.picture[0].psnr, r.picture[1].psnr); };
    int met = 0, total = 0;
    out << "Targets (one thread; texels n-c and picture, each on both roundings):\n";
    for (const std::string& vol : volumes) {
        struct Target {
            const char* ours;
            const char* peer;
            double speed;      // ours at least this many times the peer's speed
            double psnr_slack; // ours at least the peer's PSNR minus this
        };
        for (const Target& t : {Target{"balanced", "stb-highqual", 3, 0}, Target{"best", "squish-clusterfit", 10, 0},
                                Target{"fast", "stb-normal", 10, 2}}) {
            const Row* a = find(vol, t.ours);
            const Row* b = find(vol, t.peer);
            if (!a || !b) continue;
            const double speed = b->m.seconds_median / a->m.seconds_median;
            const double texel[2] = {a->m.psnr_rgba_nonconst - b->m.psnr_rgba_nonconst,
                                     a->m.psnr_rgba_nonconst_truncate - b->m.psnr_rgba_nonconst_truncate};
            const double pic[2] = {a->picture[0].psnr - b->picture[0].psnr, a->picture[1].psnr - b->picture[1].psnr};
            const bool ok = speed >= t.speed && texel[0] >= -t.psnr_slack && texel[1] >= -t.psnr_slack &&
                            pic[0] >= -t.psnr_slack && pic[1] >= -t.psnr_slack;
            char line[400];
            std::snprintf(line, sizeof line,
                          "  %-32s %-8s vs %-17s speed %5.2fx (>= %gx)  n-c %+.2f / %+.2f dB  picture %+.2f / %+.2f dB  %s\n",
                          vol.c_str(), t.ours, t.peer, speed, t.speed, texel[0], texel[1], pic[0], pic[1],
                          ok ? "met" : "NOT MET");
            out << line;
            met += ok;
            ++total;
        }
        std::vector<const Row*> ranked;
        for (const Row& r : rows)
            if (r.volume == vol && r.pictured) ranked.push_back(&r);
        std::sort(ranked.begin(), ranked.end(), [&](const Row* x, const Row* y) { return worse(*x) > worse(*y); });
        out << "    by picture:";
        for (const Row* r : ranked) out << " " << r->encoder << " " << fmt(worse(*r));
        out << "\n";
    }
    out << met << " of " << total << " targets met\n";
    return out.str();
}

}  // namespace

int bench_compress(const CommandArgs& all) {
    // --threads and --quality take lists here; peel them off before the shared options.
    std::vector<unsigned> threads;
    for (unsigned t : {1u, 2u, 4u, 6u, 8u, 10u})
        if (t <= std::max(1u, std::thread::hardware_concurrency())) threads.push_back(t);
    std::vector<Bc3Quality> qualities = {Bc3Quality::Fast, Bc3Quality::Balanced, Bc3Quality::Best};
    std::string only;  // keep the default volumes whose label contains this
    CommandArgs argv;
    for (std::size_t i = 0; i < all.size(); ++i) {
        if (all[i] == "--threads" && i + 1 < all.size()) {
            threads = parse_threads(all[++i]);
        } else if (all[i] == "--only" && i + 1 < all.size()) {
            only = all[++i];
        } else if (all[i] == "--quality" && i + 1 < all.size()) {
            qualities.clear();
            for (auto& q : split_list(all[++i])) {
                auto p = parse_quality(q);
                if (!p) throw Error("--quality: '" + q + "' is not fast, balanced or best");
                qualities.push_back(*p);
            }
        } else {
            argv.push_back(all[i]);
        }
    }
    Args args(argv, {"--peers", "--orthographic"});
    bool peers = args.flag("--peers");
    auto repeats = args.count("--repeats", 1, 1000).value_or(5);
    auto csv = args.value("--csv");
    auto plot = args.value("--plot");
    std::vector<BenchVolume> volumes;
    if (!args.values("--volume").empty() || !args.positionals().empty()) {
        if (!only.empty())
            throw Error("--only '" + only + "': it picks among the default volumes; with --volume or a scene, "
                        "name the volumes themselves");
        for (const VolumeSpec& spec : scene_from_args(args).volumes)
            volumes.push_back({spec, std::filesystem::path(spec.path).filename().string()});
    } else {
        Scene ignored = scene_from_args(args);  // still validates and consumes shared options
        volumes = default_volumes();
        std::erase_if(volumes, [&](const BenchVolume& b) { return b.label.find(only) == std::string::npos; });
        if (volumes.empty()) throw Error("--only: no benchmark volume's label contains '" + only + "'");
        if (auto tf = args.value("--tf"))
            for (auto& v : volumes) v.spec.tf = *tf;
    }
    args.finish();
    if (peers && !peers_available())
        throw Error("--peers: this build has no stb_dxt/libsquish (install libstb-dev libsquish-dev, rebuild)");

    std::cout << "voltex bench compress\n" << machine_description() << "\n"
              << "median of " << repeats << " runs after one warm-up; time excludes reading and classification.\n"
              << "Texels: bc3's straight colour (classify_straight). PSNR n-c: RGBA over non-constant blocks, on a\n"
              << "decoder rounding the interpolants to nearest and on one truncating them (lavapipe does). Picture:\n"
              << "CPU reference of the decoded texels, 128x128, half-voxel steps, against the TF at the voxels in\n"
              << "double precision; bias = worst mean channel error, chroma = worst mean |d(G-R)|, |d(G-B)| (/255).\n\n";
    std::vector<Row> rows;
    WorkerPool pool;
    for (const BenchVolume& bv : volumes) {
        Scene one;
        one.volumes = {bv.spec};
        one.volumes[0].encoding = Encoding::Rgba8;
        one.render.width = one.render.height = 128;
        PreparedScene prepared = prepare_scene(one, pool, {65536, false});
        const PreparedVolume& v = prepared.volumes[0];
        const RgbaVolume texels = classify_straight(v.scalars, v.textures.tf, pool);
        const ReferenceImage truth = exact_picture(prepared, pool);
        std::cout << bv.label << ": " << texels.dims[0] << "x" << texels.dims[1] << "x" << texels.dims[2] << ", "
                  << shown_path(v.scalars.source) << "\n";
        auto picture = [&](Row& r) {
            for (int k = 0; k < 2; ++k)
                r.picture[k] = picture_error(
                    prepared, decode_texture(r.m.texture, pool, k ? bc::Rounding::Truncate : bc::Rounding::Nearest),
                    truth, pool);
            r.pictured = true;
            r.m.texture = {};
        };
        for (Bc3Quality q : qualities) {
            double one_thread = 0;
            for (unsigned t : threads) {
                Row r{bv.label, quality_name(q), t, measure_codec(texels, q, t, int(repeats))};
                if (t == threads.front()) one_thread = r.m.seconds_median;  // speed-up over the first count (1 by default)
                r.speedup = one_thread > 0 ? one_thread / r.m.seconds_median : 1;
                if (t == threads.front()) picture(r);
                r.m.texture = {};
                rows.push_back(std::move(r));
            }
        }
        if (peers)
            for (PeerEncoder p : {PeerEncoder::StbNormal, PeerEncoder::StbHighQual, PeerEncoder::SquishRangeFit,
                                  PeerEncoder::SquishClusterFit}) {
                Row r{bv.label, peer_name(p), 1, measure_codec(texels, p, 1, int(repeats))};
                picture(r);
                rows.push_back(std::move(r));
            }
    }

    std::ostringstream table, csv_text;
    char line[640];
    std::snprintf(line, sizeof line, "%-32s %-17s %3s %9s %8s %6s %7s %7s %7s %7s %5s %6s %7s %7s %5s %5s\n",
                  "volume", "encoder", "thr", "seconds", "Mvox/s", "speed", "rgb", "alpha", "n-c", "n-c tr", "max",
                  "fast%", "picture", "pic tr", "bias", "chrom");
    table << line;
    csv_text << "volume,encoder,threads,seconds_median,mvoxels_per_s,speedup,psnr_rgb,psnr_alpha,psnr_rgba,"
                "psnr_rgba_nonconst,psnr_rgba_truncate,psnr_rgba_nonconst_truncate,max_error,fast_path_share,"
                "picture_psnr,picture_psnr_truncate,picture_worst_bias,picture_chroma\n";
    for (const Row& r : rows) {
        const std::string pic = r.pictured ? fmt(r.picture[0].psnr) : "-", pic_t = r.pictured ? fmt(r.picture[1].psnr) : "-";
        const std::string bias = r.pictured ? fmt(worst_bias(r)) : "-";
        const std::string chroma = r.pictured ? fmt(std::max(r.picture[0].chroma, r.picture[1].chroma)) : "-";
        std::snprintf(line, sizeof line, "%-32s %-17s %3u %9.4f %8.1f %6.2f %7s %7s %7s %7s %5d %5.1f%% %7s %7s %5s %5s\n",
                      r.volume.c_str(), r.encoder.c_str(), r.threads, r.m.seconds_median, r.m.mvoxels_per_s,
                      r.speedup, fmt(r.m.psnr_rgb).c_str(), fmt(r.m.psnr_alpha).c_str(),
                      fmt(r.m.psnr_rgba_nonconst).c_str(), fmt(r.m.psnr_rgba_nonconst_truncate).c_str(),
                      r.m.max_error, 100 * r.m.fast_path_share, pic.c_str(), pic_t.c_str(), bias.c_str(),
                      chroma.c_str());
        table << line;
        csv_text << '"' << r.volume << "\"," << r.encoder << "," << r.threads << "," << r.m.seconds_median << ","
                 << r.m.mvoxels_per_s << "," << r.speedup << "," << r.m.psnr_rgb << "," << r.m.psnr_alpha << ","
                 << r.m.psnr_rgba << "," << r.m.psnr_rgba_nonconst << "," << r.m.psnr_rgba_truncate << ","
                 << r.m.psnr_rgba_nonconst_truncate << "," << r.m.max_error << "," << r.m.fast_path_share << ",";
        if (r.pictured)
            csv_text << r.picture[0].psnr << "," << r.picture[1].psnr << "," << worst_bias(r) << ","
                     << std::max(r.picture[0].chroma, r.picture[1].chroma) << "\n";
        else
            csv_text << ",,,\n";
    }
    std::cout << "\n" << table.str();
    if (peers) std::cout << "\n" << target_report(rows);
    const std::string text = "# " + machine_description() + "\n" + csv_text.str();
    if (csv) write_file_atomically(*csv, [&](std::ostream& o) { o << text; });
    if (plot) {
        PlotCsv data(csv, *plot, text);
        const std::vector<std::string> machine = {"--machine", machine_description()};
        run_plot_script("compress-time", data.path(), *plot, machine);
        run_plot_script("compress-psnr", data.path(), with_suffix(*plot, "psnr"), machine);
        std::cout << "plots: " << *plot << ", " << with_suffix(*plot, "psnr") << "\n";
    }
    return 0;
}

}  // namespace voltex
