#!/usr/bin/python3
"""Renders voltex's benchmark frames with VTK, as a peer: `voltex bench render --peers`.

voltex starts this script once as a child process and sends it one job, then one frame
command at a time, so that VTK's frames interleave with voltex's own in one run. VTK renders
the same volume, transfer function, camera, image size and sample distance with two ray
casters: vtkFixedPointVolumeRayCastMapper (CPU) and vtkGPUVolumeRayCastMapper (OpenGL; on a
machine without a GPU that is Mesa llvmpipe, which is still a CPU).

The shebang names /usr/bin/python3 on purpose: Debian's python3-vtk9 (VTK 9.1) installs for
the system Python only. VTK's OpenGL windows need an X display even when rendering offscreen;
without one, run it as
    xvfb-run -a -s "-screen 0 1024x1024x24" scripts/vtk_peer.py

Protocol: no arguments. stdin and stdout carry one JSON object per line each way; every
request gets exactly one line back, flushed at once. Nothing else is written to stdout (fd 1
is pointed at stderr at start-up, so VTK, Mesa and Python chatter lands on stderr).

1. The job, first line:
     {"volume": {"path": RAW, "dims": [nx, ny, nz], "type": "float32",
                 "index_to_world": [16 numbers, column-major 4x4, voxel index -> voxel centre]},
      "tf": {"color": [[x, r, g, b], ...], "opacity": [[x, a], ...]},
      "opacity_unit_distance": 1.0,
      "width": 512, "height": 512, "background": [r, g, b],
      "sample_distance": 0.5, "threads": 2, "renderers": ["fixed-point", "gpu"]}
   RAW is little-endian float32, x fastest. TF x values are in the scalars' units, piecewise
   linear, clamped outside; opacity is per opacity_unit_distance world units. Answer:
     {"ok": true, "vtk": VERSION, "renderers": [...], "opengl": GL_RENDERER or null}
   or {"ok": false, "error": "..."} and exit status 1.
2. Frames, one per line:
     {"renderer": "gpu", "camera": {"position": [x, y, z], "focal_point": [x, y, z],
      "view_up": [x, y, z], "view_angle": 30.0, "parallel": false, "parallel_scale": 100.0,
      "clipping_range": [near, far]}, "png": PATH or null}
   view_angle is the vertical field of view in degrees; parallel_scale is half the view
   height in world units; without clipping_range VTK fits it to the volume. Answer:
     {"ok": true, "ms": 12.3}   (Render() until the frame is finished; PNG writing excluded)
   or {"ok": false, "error": "..."}; the script keeps running after a frame error.
   The PNG is RGB, upright (first row = top of the view), written to PATH.tmp and renamed.
3. {"quit": true} or end of stdin: exit status 0.
"""
import json
import os
import re
import sys
import time

# Keep the protocol channel private before anything native is loaded: VTK's and Mesa's C
# code may print to fd 1, and a stray line there would break the caller's parser.
_proto = os.fdopen(os.dup(1), "w", buffering=1)
os.dup2(2, 1)
sys.stdout = sys.stderr

import numpy as np  # noqa: E402
from vtkmodules.util.numpy_support import numpy_to_vtk  # noqa: E402
from vtkmodules.util.misc import calldata_type  # noqa: E402
from vtkmodules.vtkCommonCore import (  # noqa: E402
    VTK_STRING, vtkCommand, vtkMultiThreader, vtkOutputWindow, vtkSMPTools, vtkVersion)
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkPiecewiseFunction  # noqa: E402
from vtkmodules.vtkCommonMath import vtkMatrix4x4  # noqa: E402
from vtkmodules.vtkIOImage import vtkPNGWriter  # noqa: E402
from vtkmodules.vtkRenderingCore import (  # noqa: E402
    vtkCamera, vtkColorTransferFunction, vtkRenderer, vtkRenderWindow, vtkVolume,
    vtkVolumeProperty, vtkWindowToImageFilter)
from vtkmodules.vtkRenderingVolume import (  # noqa: E402
    vtkFixedPointVolumeRayCastMapper, vtkGPUVolumeRayCastMapper)
import vtkmodules.vtkRenderingOpenGL2  # noqa: E402,F401  (registers the OpenGL window classes)
import vtkmodules.vtkRenderingVolumeOpenGL2  # noqa: E402,F401  (the real GPU mapper)

RENDERERS = ("fixed-point", "gpu")


def send(obj):
    _proto.write(json.dumps(obj) + "\n")
    _proto.flush()


def log(message):
    print("vtk_peer: " + message, file=sys.stderr, flush=True)


def one_line(message):
    return " ".join(str(message).split()) or "unknown error"


def describe(e):
    # A missing JSON field surfaces as a bare KeyError('name'); say what it means.
    if isinstance(e, KeyError):
        return "missing field %s" % e
    return one_line("%s: %s" % (type(e).__name__, e))


class ErrorCatcher:
    """Collects vtkErrorMacro messages of the objects it watches.

    VTK reports render failures (shader compile, texture too big...) as error events, not
    exceptions; with an observer attached the message goes here instead of the output window,
    so a failed frame can be answered as an error instead of as a fast black frame.
    """

    def __init__(self):
        self.errors = []

    def watch(self, obj):
        obj.AddObserver(vtkCommand.ErrorEvent, self._on_error)

    @calldata_type(VTK_STRING)  # have VTK pass the message text as call data
    def _on_error(self, _obj, _event, message=None):
        # Drop VTK's "ERROR: In <source file>, line <n>" prefix: noise in a one-line answer.
        text = re.sub(r"^ERROR: In \S+, line \d+ ", "", one_line(message))
        log("VTK error: " + text)
        self.errors.append(text)

    def take(self):
        errors, self.errors = self.errors, []
        return errors


def placement(m16, dims):
    """Splits voltex's index_to_world into VTK's spacing, a flip flag and a UserMatrix.

    vtkImageData cannot hold a rotation, and the mappers measure sample_distance (and the
    opacity correction) in the image's own coordinates, index * spacing. So the per-axis
    lengths go into the spacing and only a rigid motion into the vtkVolume's UserMatrix;
    then image distances are world distances.
    """
    m = np.array(m16, dtype=float).reshape(4, 4).T  # column-major in, m[row, col] here
    if not np.allclose(m[3], [0, 0, 0, 1]):
        raise ValueError("index_to_world is not affine (bottom row must be 0 0 0 1)")
    a = m[:3, :3].copy()
    t = m[:3, 3].copy()
    spacing = np.linalg.norm(a, axis=0)
    if np.any(spacing <= 0) or abs(np.linalg.det(a)) < 1e-12 * np.prod(spacing):
        raise ValueError("index_to_world is singular")
    flip_x = np.linalg.det(a) < 0
    if flip_x:
        # A reflection in the UserMatrix would make the box left-handed, a corner case for
        # ray casters that assume right-handed boxes (face culling of the GPU mapper's proxy
        # box, ray/box clipping). VTK 9.1 coped in tests, camera outside and inside the box,
        # but only to within rounding, while reversing the data along x gave images
        # bit-identical to the same volume placed without reflection. So: index i becomes
        # nx-1-i, which negates M's first column and moves its origin to the far x corner;
        # the world picture is unchanged and what remains is a proper rotation.
        t = t + a[:, 0] * (dims[0] - 1)
        a[:, 0] = -a[:, 0]
    rotation = a / spacing
    if not np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-5):
        # A sheared M has no rigid part; VTK 9.1's image data has no direction matrix to
        # absorb it, and a non-rigid UserMatrix would distort sample distances.
        raise ValueError("index_to_world has shear (columns not orthogonal)")
    user = vtkMatrix4x4()
    for r in range(3):
        for c in range(3):
            user.SetElement(r, c, rotation[r, c])
        user.SetElement(r, 3, t[r])
    return spacing, flip_x, user


def load_volume(vol):
    if vol.get("type", "float32") != "float32":
        raise ValueError("volume type %r not supported (float32 only)" % vol.get("type"))
    dims = [int(d) for d in vol["dims"]]
    if len(dims) != 3 or min(dims) < 2:
        raise ValueError("dims must be three sizes of at least 2")
    data = np.fromfile(vol["path"], dtype="<f4")
    if data.size != dims[0] * dims[1] * dims[2]:
        raise ValueError("%s holds %d floats, dims say %d"
                         % (vol["path"], data.size, dims[0] * dims[1] * dims[2]))
    spacing, flip_x, user = placement(vol["index_to_world"], dims)
    if flip_x:
        data = np.ascontiguousarray(data.reshape(dims[2], dims[1], dims[0])[:, :, ::-1])
        data = data.reshape(-1)
    image = vtkImageData()
    image.SetDimensions(dims)
    image.SetSpacing(spacing.tolist())
    image.SetOrigin(0.0, 0.0, 0.0)
    # VTK's point order (x fastest) is the raw file's order, so the array goes in flat.
    # deep=False shares numpy's buffer; the caller keeps `data` alive.
    scalars = numpy_to_vtk(data, deep=False)
    scalars.SetName("scalars")
    image.GetPointData().SetScalars(scalars)
    return image, data, user, flip_x


def make_property(job):
    tf = job["tf"]
    color = vtkColorTransferFunction()
    for x, r, g, b in tf["color"]:
        color.AddRGBPoint(float(x), float(r), float(g), float(b))
    color.ClampingOn()
    opacity = vtkPiecewiseFunction()
    for x, a in tf["opacity"]:
        opacity.AddPoint(float(x), float(a))
    opacity.ClampingOn()
    prop = vtkVolumeProperty()
    prop.SetColor(color)
    prop.SetScalarOpacity(opacity)
    prop.SetScalarOpacityUnitDistance(float(job.get("opacity_unit_distance", 1.0)))
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()
    # The fixed-point mapper's first render asks the property for its gradient opacity, which
    # creates a default (constant 1) one; unless it is disabled, the GPU mapper then samples
    # gradients in its shader, for the same picture: 2.5x slower frames on llvmpipe.
    prop.DisableGradientOpacityOn()
    return prop


def make_mapper(name, sample_distance, threads):
    # Every automatic adjustment off: the caller compares frame times at one fixed world-space
    # sample distance, with one ray per pixel.
    if name == "fixed-point":
        mapper = vtkFixedPointVolumeRayCastMapper()
        mapper.SetNumberOfThreads(threads)
        # Only used when the mapper thinks a render is interactive (auto-adjust on); set to
        # the same value so no path can change the sampling.
        mapper.SetInteractiveSampleDistance(sample_distance)
        mapper.SetImageSampleDistance(1.0)
        mapper.SetMinimumImageSampleDistance(1.0)
        mapper.SetMaximumImageSampleDistance(1.0)
    else:
        mapper = vtkGPUVolumeRayCastMapper()
        mapper.UseJitteringOff()
        mapper.SetImageSampleDistance(1.0)
        mapper.SetMinimumImageSampleDistance(1.0)
        mapper.SetMaximumImageSampleDistance(1.0)
    mapper.AutoAdjustSampleDistancesOff()
    mapper.LockSampleDistanceToInputSpacingOff()
    mapper.SetSampleDistance(sample_distance)
    mapper.SetBlendModeToComposite()
    return mapper


def gl_renderer_string(window):
    # ReportCapabilities needs a context; Initialize makes one without rendering a frame.
    window.Initialize()
    for line in (window.ReportCapabilities() or "").splitlines():
        if line.lower().startswith("opengl renderer string:"):
            return line.split(":", 1)[1].strip() or None
    return None


class Peer:
    def __init__(self, job):
        self.width = int(job["width"])
        self.height = int(job["height"])
        if self.width < 1 or self.height < 1:
            raise ValueError("width and height must be positive")
        sample_distance = float(job["sample_distance"])
        if not sample_distance > 0:
            raise ValueError("sample_distance must be positive")
        threads = max(1, int(job.get("threads", 1)))
        if not os.environ.get("DISPLAY"):
            # VTK 9.1's X window class aborts the process without a display; say why instead.
            raise RuntimeError("no X display (DISPLAY unset): run under xvfb-run")
        names = list(job["renderers"])
        for name in names:
            if name not in RENDERERS:
                raise ValueError("unknown renderer %r (known: %s)" % (name, ", ".join(RENDERERS)))
        if len(set(names)) != len(names):
            raise ValueError("a renderer is named twice")
        # Cap every VTK thread pool (the fixed-point caster's vtkMultiThreader, the
        # space-leaping filter's threads, SMP loops) at the job's thread count, so VTK uses
        # the cores voltex is given and no more.
        vtkMultiThreader.SetGlobalMaximumNumberOfThreads(threads)
        vtkMultiThreader.SetGlobalDefaultNumberOfThreads(threads)
        vtkSMPTools.Initialize(threads)
        # Mesa's llvmpipe (the "GPU" mapper on a machine without one) rasterises with its own
        # thread pool, sized from LP_NUM_THREADS when the first context is made, which is
        # below. A caller's own setting wins.
        os.environ.setdefault("LP_NUM_THREADS", str(threads))

        self.image, self._data, user, flipped = load_volume(job["volume"])
        background = [float(c) for c in job.get("background", [0.0, 0.0, 0.0])]
        self.errors = ErrorCatcher()
        self.views = {}
        self.opengl = None
        for name in names:
            mapper = make_mapper(name, sample_distance, threads)
            mapper.SetInputData(self.image)
            volume = vtkVolume()
            volume.SetMapper(mapper)
            # One property per renderer, so that a renderer's frames cannot depend on whether
            # the other one has rendered yet (see DisableGradientOpacityOn in make_property).
            volume.SetProperty(make_property(job))
            volume.SetUserMatrix(user)
            # A camera of our own: the renderer's lazily made default one would be reset to
            # fit the volume the first time it is asked for.
            camera = vtkCamera()
            renderer = vtkRenderer()
            renderer.SetBackground(background)
            renderer.SetActiveCamera(camera)
            renderer.AddVolume(volume)
            window = vtkRenderWindow()
            window.SetOffScreenRendering(1)
            window.SetMultiSamples(0)
            window.SetSize(self.width, self.height)
            window.AddRenderer(renderer)
            for obj in (mapper, renderer, window):
                self.errors.watch(obj)
            if self.opengl is None:
                self.opengl = gl_renderer_string(window)
            self.views[name] = (window, renderer, camera)
        errors = self.errors.take()
        if errors:
            raise RuntimeError(errors[0])
        log("job: dims %s, spacing %s, %s, %dx%d, sample distance %g, %d threads, %s"
            % (self.image.GetDimensions(), self.image.GetSpacing(),
               "x flipped (reflection in index_to_world)" if flipped else "no flip",
               self.width, self.height, sample_distance, threads, ", ".join(names)))

    def frame(self, request):
        name = request.get("renderer")
        if name not in self.views:
            raise ValueError("renderer %r is not in the job" % name)
        window, renderer, camera = self.views[name]
        set_camera(camera, renderer, request["camera"])
        self.errors.take()
        start = time.perf_counter()
        window.Render()
        # Render() only queues GL work (the fixed-point image also goes up as a texture);
        # glFinish makes the time the frame's, not the submission's.
        window.WaitForCompletion()
        ms = (time.perf_counter() - start) * 1000.0
        errors = self.errors.take()
        if errors:
            raise RuntimeError(errors[0])
        png = request.get("png")
        if png:
            write_png(window, png, self.errors)
        return ms


def vec3(value, what):
    v = [float(c) for c in value]
    if len(v) != 3:
        raise ValueError("camera %s must have three numbers" % what)
    return v


def set_camera(camera, renderer, cam):
    camera.SetPosition(vec3(cam["position"], "position"))
    camera.SetFocalPoint(vec3(cam["focal_point"], "focal_point"))
    camera.SetViewUp(vec3(cam["view_up"], "view_up"))
    camera.SetViewAngle(float(cam.get("view_angle", 30.0)))
    camera.SetUseHorizontalViewAngle(0)
    camera.SetParallelProjection(1 if cam.get("parallel", False) else 0)
    if "parallel_scale" in cam and cam["parallel_scale"] is not None:
        camera.SetParallelScale(float(cam["parallel_scale"]))
    clip = cam.get("clipping_range")
    if clip is None:
        renderer.ResetCameraClippingRange()
    else:
        near, far = float(clip[0]), float(clip[1])
        if not 0 < near < far:
            raise ValueError("clipping_range must be 0 < near < far")
        camera.SetClippingRange(near, far)


def write_png(window, path, errors):
    grab = vtkWindowToImageFilter()
    grab.SetInput(window)
    # The frame just rendered is read back as it is: no second render, back buffer (where
    # offscreen windows draw).
    grab.ShouldRerenderOff()
    grab.ReadFrontBufferOff()
    grab.SetInputBufferTypeToRGB()
    errors.watch(grab)
    grab.Update()
    tmp = path + ".tmp"
    writer = vtkPNGWriter()
    errors.watch(writer)
    writer.SetFileName(tmp)
    # vtkPNGWriter writes VTK's bottom-up rows top row first, so the PNG is upright.
    writer.SetInputConnection(grab.GetOutputPort())
    writer.Write()
    failed = errors.take()
    if failed or not os.path.exists(tmp):
        raise RuntimeError("could not write %s%s" % (tmp, ": " + failed[0] if failed else ""))
    os.replace(tmp, path)


def main():
    # VTK's output window prints plain-text messages on stdout by default; fd 1 is stderr by
    # now, but say so to VTK too rather than rely on the redirection alone.
    vtkOutputWindow.GetInstance().SetDisplayModeToAlwaysStdErr()

    line = sys.stdin.readline()
    if not line.strip():
        send({"ok": False, "error": "no job on stdin"})
        return 1
    try:
        job = json.loads(line)
        peer = Peer(job)
    except Exception as e:  # noqa: BLE001  any failure ends the job with one line
        send({"ok": False, "error": describe(e)})
        return 1
    send({"ok": True, "vtk": vtkVersion.GetVTKVersion(), "renderers": list(peer.views),
          "opengl": peer.opengl})

    for line in sys.stdin:
        if not line.strip():
            continue
        try:
            request = json.loads(line)
            if request.get("quit"):
                break
            ms = peer.frame(request)
            send({"ok": True, "ms": round(ms, 3)})
        except Exception as e:  # noqa: BLE001  a bad frame must not end the run
            send({"ok": False, "error": describe(e)})
    return 0


if __name__ == "__main__":
    sys.exit(main())
