#!/usr/bin/python3
"""Side-by-side benchmark: volart's ray caster against VTK's vtkFixedPointVolumeRayCastMapper.

Both render the CT head (data/cthead.nrrd, 256x256x113, spacing 1 1 2) at 512x512 with
the same transfer function (colour and opacity points), camera, sample distance (0.5), lights and
material, on two threads. The two are run alternately, round after round, so that load on this
shared machine hits both alike; the script prints each median and the ratio, and writes both
images side by side into docs/images/.

Run (after a build):  xvfb-run -a examples/compare_vtk.py [--rounds 4] [--frames 5]
It installs Debian's python3-vtk9, python3-numpy and xvfb if they are missing (as root); they
are peers for this comparison only, never build dependencies.
"""
import argparse
import gzip
import os
import re
import shutil
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def ensure_packages():
    try:
        import numpy  # noqa: F401
        import vtk  # noqa: F401
        return
    except ImportError:
        pass
    print("compare_vtk: installing python3-vtk9 python3-numpy xvfb (Debian packages)", flush=True)
    subprocess.run(["apt-get", "install", "-y", "-q", "python3-vtk9", "python3-numpy", "xvfb"],
                   check=True, env=dict(os.environ, DEBIAN_FRONTEND="noninteractive"))


def read_nrrd(path):
    """The sample NRRDs (data/): attached header ending at the first empty line, raw or gzip
    little-endian."""
    import numpy as np
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"\n\n") + 2
    header = data[:end].decode("ascii")
    fields = dict(line.split(": ", 1) for line in header.splitlines()[1:]
                  if ": " in line and not line.startswith("#"))
    sizes = [int(v) for v in fields["sizes"].split()]
    spacing = [float(v) for v in fields.get("spacings", "1 1 1").split()]
    types = {"short": "<i2", "int16": "<i2", "unsigned char": "u1", "uchar": "u1", "uint8": "u1"}
    encoding = fields["encoding"].strip()
    assert encoding in ("raw", "gzip", "gz"), "this script reads raw or gzip NRRD only"
    body = data[end:] if encoding == "raw" else gzip.decompress(data[end:])
    voxels = np.frombuffer(body, dtype=types[fields["type"]])
    return voxels.reshape(sizes[::-1]), sizes, spacing


def parse_header(text):
    cam = re.search(r"# camera: eye=(\S+) target=(\S+) up=(\S+) fov=(\S+)", text)
    vec = lambda s: [float(v) for v in s.split(",")]
    return {"eye": vec(cam.group(1)), "target": vec(cam.group(2)), "up": vec(cam.group(3)),
            "fov": float(cam.group(4))}


def run_volart(bench, config, frames, png_prefix=None):
    cmd = [bench, "--configs", config, "--iters", str(frames), "--warmup", "2"]
    if png_prefix:
        cmd += ["--png", png_prefix]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True,
                         env=dict(os.environ, POCL_CACHE_DIR=os.path.join(ROOT, "build/pocl-cache"))).stdout
    line = next(l for l in out.splitlines() if l.startswith("bench=render"))
    return float(re.search(r"median_ms=(\S+)", line).group(1)), out


class VtkRenderer:
    """The same scene in VTK: ImageData built by hand (vtkNrrdReader reads these as cell data)."""

    def __init__(self, volume, sizes, spacing, camera, iso):
        import vtk
        from vtk.util import numpy_support
        vtk.vtkMultiThreader.SetGlobalMaximumNumberOfThreads(2)
        image = vtk.vtkImageData()
        image.SetDimensions(*sizes)
        image.SetSpacing(*spacing)
        scalars = numpy_support.numpy_to_vtk(volume.ravel(), deep=True,
                                             array_type=vtk.VTK_SHORT)
        image.GetPointData().SetScalars(scalars)
        self.mapper = vtk.vtkFixedPointVolumeRayCastMapper()
        self.mapper.SetInputData(image)
        self.mapper.SetNumberOfThreads(2)
        self.mapper.AutoAdjustSampleDistancesOff()  # full quality every frame
        self.mapper.LockSampleDistanceToInputSpacingOff()
        self.mapper.SetSampleDistance(0.5)
        self.mapper.SetImageSampleDistance(1.0)
        color = vtk.vtkColorTransferFunction()
        for v, r, g, b in [(0, 0, 0, 0), (700, .85, .55, .45), (1100, .9, .65, .55),
                           (1400, .95, .92, .85), (3272, 1, 1, 1)]:
            color.AddRGBPoint(v, r, g, b)
        opacity = vtk.vtkPiecewiseFunction()
        for v, a in [(0, 0), (650, 0), (800, .025), (1150, .025), (1300, 0), (1400, 0),
                     (1600, .85), (3272, .95)]:
            opacity.AddPoint(v, a)
        prop = vtk.vtkVolumeProperty()
        prop.SetColor(color)
        prop.SetScalarOpacity(opacity)
        prop.SetScalarOpacityUnitDistance(1.0)  # opacity per voxel of 1 mm, as in volart
        prop.SetInterpolationTypeToLinear()
        prop.ShadeOn()
        prop.SetAmbient(0.25)
        prop.SetDiffuse(0.75)
        prop.SetSpecular(0.3)
        prop.SetSpecularPower(32)
        self.volume = vtk.vtkVolume()
        self.volume.SetMapper(self.mapper)
        self.volume.SetProperty(prop)
        # volart's bench turns the head upright: 180 degrees about x.
        self.volume.RotateX(180)
        self.renderer = vtk.vtkRenderer()
        self.renderer.AddVolume(self.volume)
        self.renderer.SetBackground(0, 0, 0)
        self.renderer.AutomaticLightCreationOff()
        for direction, intensity in [((0.5, -0.8, -0.4), 0.9), ((-0.7, -0.3, 0.2), 0.3)]:
            light = vtk.vtkLight()
            light.SetLightTypeToSceneLight()
            light.SetPositional(False)
            light.SetFocalPoint(0, 0, 0)
            light.SetPosition(*[-d for d in direction])
            light.SetIntensity(intensity)
            self.renderer.AddLight(light)
        cam = self.renderer.GetActiveCamera()
        cam.SetPosition(*camera["eye"])
        cam.SetFocalPoint(*camera["target"])
        cam.SetViewUp(*camera["up"])
        cam.SetViewAngle(camera["fov"])
        self.renderer.ResetCameraClippingRange()
        self.window = vtk.vtkRenderWindow()
        self.window.SetOffScreenRendering(1)
        self.window.SetSize(512, 512)
        self.window.AddRenderer(self.renderer)
        self.window.SetDesiredUpdateRate(0.0001)

    def frame(self):
        self.volume.Modified()  # render again, not from a cached image
        t0 = time.perf_counter()
        self.window.Render()
        return (time.perf_counter() - t0) * 1e3

    def median(self, frames):
        for _ in range(2):
            self.frame()
        return statistics.median(self.frame() for _ in range(frames))

    def save(self, path):
        import vtk
        grab = vtk.vtkWindowToImageFilter()
        grab.SetInput(self.window)
        grab.ReadFrontBufferOff()
        grab.Update()
        writer = vtk.vtkPNGWriter()
        writer.SetFileName(path)
        writer.SetInputConnection(grab.GetOutputPort())
        writer.Write()


def side_by_side(left, right, out):
    import numpy as np
    import vtk
    from vtk.util import numpy_support
    arrays = []
    for path in (left, right):
        reader = vtk.vtkPNGReader()
        reader.SetFileName(path)
        reader.Update()
        img = reader.GetOutput()
        w, h, _ = img.GetDimensions()
        a = numpy_support.vtk_to_numpy(img.GetPointData().GetScalars())
        arrays.append(a.reshape(h, w, -1)[:, :, :3])
    both = np.concatenate(arrays, axis=1)
    h, w, _ = both.shape
    img = vtk.vtkImageData()
    img.SetDimensions(w, h, 1)
    img.GetPointData().SetScalars(numpy_support.numpy_to_vtk(both.reshape(-1, 3), deep=True))
    writer = vtk.vtkPNGWriter()
    writer.SetFileName(out)
    writer.SetInputData(img)
    writer.Write()


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rounds", type=int, default=4)
    parser.add_argument("--frames", type=int, default=5)
    parser.add_argument("--bench", default=os.path.join(ROOT, "build/examples/bench_render"))
    parser.add_argument("--volume", default=os.path.join(ROOT, "data/cthead.nrrd"))
    args = parser.parse_args()
    ensure_packages()
    if not os.path.exists(args.bench):
        sys.exit("compare_vtk: build first (./quickstart render): %s is missing" % args.bench)

    volume, sizes, spacing = read_nrrd(args.volume)
    _, header = run_volart(args.bench, "dvr_shaded", 1)
    camera = parse_header(header)
    print("\n".join(l for l in header.splitlines() if l.startswith("#")))
    vtk_renderer = VtkRenderer(volume, sizes, spacing, camera, iso=1500)
    images = os.path.join(ROOT, "docs/images")
    os.makedirs(images, exist_ok=True)

    for config in ("dvr_shaded",):
        volart_ms, vtk_ms = [], []
        for r in range(args.rounds):
            vtk_ms.append(vtk_renderer.median(args.frames))
            png = os.path.join(images, "compare_volart_") if r == 0 else None
            volart_ms.append(run_volart(args.bench, config, args.frames, png)[0])
            print("round %d: vtk %.1f ms, volart %.1f ms" % (r + 1, vtk_ms[-1], volart_ms[-1]),
                  flush=True)
        vtk_renderer.save(os.path.join(images, "compare_vtk_dvr_shaded.png"))
        v, k = statistics.median(volart_ms), statistics.median(vtk_ms)
        print("compare=render mode=%s size=512x512 step=0.5 volart_median_ms=%.1f "
              "vtk_median_ms=%.1f ratio=%.2f (volart time / vtk time)" % (config, v, k, v / k))
        side_by_side(os.path.join(images, "compare_volart_dvr_shaded.png"),
                     os.path.join(images, "compare_vtk_dvr_shaded.png"),
                     os.path.join(images, "compare_dvr_shaded.png"))
        print("images: docs/images/compare_dvr_shaded.png (left volart, right VTK)")


if __name__ == "__main__":
    main()
