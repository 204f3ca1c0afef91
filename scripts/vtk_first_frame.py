#!/usr/bin/env python3
"""What a VTK user waits for: read a NIfTI volume and show its first frame.

Usage (under Xvfb; VTK from Debian's python3-vtk9):
    xvfb-run -a /usr/bin/python3 scripts/vtk_first_frame.py VOLUME.nii.gz [--cpu] [--size 512]

Reads the file with vtkNIFTIImageReader, then renders one 512x512 frame with the GPU ray
caster (or with --cpu the fixed-point CPU ray caster) at a sample distance of half the
smallest voxel, a grayscale ramp TF over the value range. Prints one line of
"load_ms=... first_frame_ms=..."; the whole process's wall time and peak memory are for
/usr/bin/time to measure beside voltex render, which is what the streaming benchmark does.
"""
import sys
import time

t_start = time.perf_counter()
import vtk  # noqa: E402  (timed: importing VTK is part of what a user waits for)
t_import = time.perf_counter()


def main(argv):
    path = argv[1]
    cpu = "--cpu" in argv
    size = int(argv[argv.index("--size") + 1]) if "--size" in argv else 512
    t0 = time.perf_counter()
    reader = vtk.vtkNIFTIImageReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    t_load = time.perf_counter()
    lo, hi = image.GetScalarRange()
    spacing = image.GetSpacing()
    colour = vtk.vtkColorTransferFunction()
    colour.AddRGBPoint(lo, 0, 0, 0)
    colour.AddRGBPoint(hi, 1, 1, 1)
    opacity = vtk.vtkPiecewiseFunction()
    opacity.AddPoint(lo, 0)
    opacity.AddPoint(lo + 0.2 * (hi - lo), 0)
    opacity.AddPoint(hi, 0.2)
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(colour)
    prop.SetScalarOpacity(opacity)
    prop.SetInterpolationTypeToLinear()
    mapper = vtk.vtkFixedPointVolumeRayCastMapper() if cpu else vtk.vtkGPUVolumeRayCastMapper()
    mapper.SetInputConnection(reader.GetOutputPort())
    mapper.SetAutoAdjustSampleDistances(0)
    mapper.SetSampleDistance(0.5 * min(spacing))
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    renderer = vtk.vtkRenderer()
    renderer.AddVolume(volume)
    window = vtk.vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetSize(size, size)
    window.AddRenderer(renderer)
    renderer.ResetCamera()
    t1 = time.perf_counter()
    window.Render()
    t_frame = time.perf_counter()
    print("import_ms=%.1f load_ms=%.1f first_frame_ms=%.1f since_start_ms=%.1f" % (
        (t_import - t_start) * 1e3, (t_load - t0) * 1e3, (t_frame - t1) * 1e3, (t_frame - t_start) * 1e3))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
