#include "scene/scene_reference.h"

namespace voltex {

std::vector<ReferenceVolume> reference_volumes(const PreparedScene& scene, ReferenceTruth truth) {
    std::vector<ReferenceVolume> out;
    for (const PreparedVolume& v : scene.volumes) {
        ReferenceVolume r;
        r.box = v.box;
        const VolumeTextures& t = v.textures;
        if (!is_scalar(t.encoding) && (truth == ReferenceTruth::Texels || !v.editable())) {
            r.rgba = &t.rgba;  // (a KTX2 texture: its classified texels are all there is)
        } else if (!is_scalar(t.encoding)) {
            r.scalars = &v.scalars;
            r.tf = &t.tf;
            r.range = v.range;
            r.classify_at_voxels = true;
        } else {
            if (!v.editable())
                throw Error(v.spec.path + ": no reference for a scalar KTX2 texture (its scalars are not kept)");
            r.scalars = &v.scalars;
            r.tf = &t.tf;
            r.range = v.range;
            r.window = t.window;
        }
        out.push_back(r);
    }
    return out;
}

ReferenceImage render_scene_reference(const PreparedScene& scene, const Camera& cam, double step_voxels,
                                      WorkerPool& pool, ReferenceTruth truth) {
    const RenderSpec& r = scene.scene.render;
    ReferenceSettings s;
    s.step = step_voxels * scene.delta0;
    s.delta0 = scene.delta0;
    s.background = glm::dvec3(r.background);
    s.blend = r.blend;
    s.shading = r.shading;
    s.window_level = r.window_level;
    s.clip_planes = r.clip_planes;
    s.cap_clip_planes = r.cap_clip_planes;
    if (r.section) s.section = section_plane(*r.section, scene.centre);
    return render_reference(reference_volumes(scene, truth), cam, s, pool);
}

ImageDiff compare_with_reference(const Rgba8Image& picture, const ReferenceImage& ref) {
    std::vector<float> rgb(ref.rgb.begin(), ref.rgb.end());
    return compare_images(rgb_from_rgba8(picture), rgb, ref.width, ref.height);
}

}  // namespace voltex
