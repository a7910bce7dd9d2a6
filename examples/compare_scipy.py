#!/usr/bin/python3
"""Times volart's voxel-mode distance volume against scipy.ndimage.distance_transform_edt.

For each size (256^3 and 512^3 by default), bench_distance makes its synthetic input (metaballs,
fixed seed), times DistanceVolume on it (the input already on the device, median of its --iters
runs) and writes the input and its result; this script times scipy on the same input, checks that
the two results agree, and prints

  compare=edt size=256^3 volart_median_ms=... volart_cpu_ms=... scipy_median_ms=... ratio=...x
  agree_max_abs=...

The two alternate (a bench run, then a scipy run, for each round after a warm-up of both), so that
other load on the machine weighs on both alike; the medians are over the rounds.
Exit status: 1 if a result disagrees (by more than 1e-3 voxel) or a ratio is below --min-ratio.
Debian's python3-scipy is the peer; if it is missing it is installed with apt-get (as root).
Usage: examples/compare_scipy.py [--bench PATH] [--sizes 256 512] [--iso 0.5] [--device SEL]
"""

import argparse
import glob
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time


def ensure_scipy():
    try:
        import numpy  # noqa: F401
        import scipy.ndimage  # noqa: F401
    except ImportError:
        print("compare_scipy: scipy is missing: installing python3-scipy python3-numpy with "
              "apt-get", flush=True)
        if os.geteuid() != 0:
            sys.exit("compare_scipy: not root; run: apt-get install python3-scipy python3-numpy")
        subprocess.run(["apt-get", "install", "-y", "python3-scipy", "python3-numpy"],
                       check=True, env=dict(os.environ, DEBIAN_FRONTEND="noninteractive"))


def find_bench():
    """The newest bench_distance in a build folder of this checkout."""
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    found = glob.glob(os.path.join(root, "build*", "examples", "bench_distance"))
    if not found:
        sys.exit("compare_scipy: no build*/examples/bench_distance here; build it or pass --bench")
    return max(found, key=os.path.getmtime)


def read_nrrd(path):
    """A raw little-endian float NRRD as written by volart: (array z-y-x, spacing x-y-z)."""
    import numpy as np
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"\n\n")
    fields = {}
    for line in data[:end].decode().splitlines()[1:]:
        if line.startswith("#") or ":" not in line:
            continue
        key, value = line.split(":", 1)
        fields[key.strip()] = value.strip()
    if fields.get("type") != "float" or fields.get("encoding") != "raw":
        sys.exit(f"compare_scipy: {path}: expected a raw float NRRD")
    sizes = [int(s) for s in fields["sizes"].split()]
    spacing = [float(s) for s in fields.get("spacings", "1 1 1").split()]
    dtype = "<f4" if fields.get("endian", "little") == "little" else ">f4"
    volume = np.frombuffer(data[end + 2:], dtype=dtype).reshape(sizes[::-1])
    return volume, spacing


def run_bench(bench, size, args, folder, write_input):
    """One bench_distance run: its median and CPU ms, and the paths of the input and result."""
    inp = os.path.join(folder, f"input_{size}.nrrd")
    out = os.path.join(folder, f"volart_{size}.nrrd")
    command = [bench, "--size", str(size), "--mode", "voxel", "--iso", str(args.iso),
               "--iters", str(args.volart_iters), "--warmup", str(args.volart_warmup),
               "--output", out]
    if write_input:
        command += ["--write-input", inp]
    if args.device:
        command += ["--device", args.device]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit(f"compare_scipy: {' '.join(command)} failed:\n{result.stdout}{result.stderr}")
    if write_input:
        sys.stdout.write("".join(l + "\n" for l in result.stdout.splitlines()
                                 if l.startswith("#")))
    line = next(l for l in result.stdout.splitlines() if l.startswith("bench=edt"))
    print(line, flush=True)
    median = float(re.search(r"median_ms=([0-9.]+)", line).group(1))
    cpu = float(re.search(r"cpu_ms=([0-9.]+)", line).group(1))
    return (median, cpu), inp, out


def time_scipy(mask, spacing, size, label):
    """One scipy run: ms and the result."""
    import scipy.ndimage
    start = time.perf_counter()
    result = scipy.ndimage.distance_transform_edt(~mask, sampling=spacing[::-1])  # z, y, x
    ms = (time.perf_counter() - start) * 1e3
    print(f"# scipy {size}^3 {label}: {ms:.0f} ms", flush=True)
    return ms, result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bench", help="bench_distance executable (default: newest build*/)")
    parser.add_argument("--sizes", type=int, nargs="+", default=[256, 512])
    parser.add_argument("--iso", type=float, default=0.5)
    parser.add_argument("--device", default="")
    parser.add_argument("--volart-iters", type=int, default=5, help="per bench run")
    parser.add_argument("--volart-warmup", type=int, default=1, help="per bench run")
    parser.add_argument("--scipy-warmup", type=int, default=1)
    parser.add_argument("--scipy-repeats", type=int, nargs="+", default=[5, 3],
                        help="rounds (bench run + scipy run) per size; the last value for "
                        "further sizes")
    parser.add_argument("--min-ratio", type=float, default=25.0)
    parser.add_argument("--keep", help="folder for the inputs and results (default: temporary)")
    args = parser.parse_args()

    ensure_scipy()
    import numpy as np
    bench = args.bench or find_bench()
    print(f"# bench: {bench}")
    print(f"# scipy {__import__('scipy').__version__}, numpy {np.__version__}", flush=True)
    ok = True
    with tempfile.TemporaryDirectory(prefix="volart-edt-") as scratch:
        folder = args.keep or scratch
        os.makedirs(folder, exist_ok=True)
        for n, size in enumerate(args.sizes):
            repeats = args.scipy_repeats[min(n, len(args.scipy_repeats) - 1)]
            _, inp, out = run_bench(bench, size, args, folder, write_input=True)  # warm-up
            volume, spacing = read_nrrd(inp)
            mask = volume >= np.float32(args.iso)
            del volume
            print(f"# {size}^3: {mask.mean() * 100:.1f}% inside, spacing {spacing}", flush=True)
            for i in range(args.scipy_warmup):
                time_scipy(mask, spacing, size, "warm-up")
            volart_times, volart_cpu, scipy_times = [], [], []
            for i in range(repeats):
                (median, cpu), _, _ = run_bench(bench, size, args, folder, write_input=False)
                volart_times.append(median)
                volart_cpu.append(cpu)
                ms, want = time_scipy(mask, spacing, size, f"run {i + 1}/{repeats}")
                scipy_times.append(ms)
            volart_ms = statistics.median(volart_times)
            scipy_ms = statistics.median(scipy_times)
            got, _ = read_nrrd(out)
            finite = np.isfinite(want)
            if not np.array_equal(finite, np.isfinite(got)):
                agree = float("inf")
            else:
                agree = float(np.max(np.abs(got[finite] - want[finite]), initial=0.0))
            ratio = scipy_ms / volart_ms
            print(f"compare=edt size={size}^3 volart_median_ms={volart_ms:.1f} "
                  f"volart_cpu_ms={statistics.median(volart_cpu):.1f} "
                  f"scipy_median_ms={scipy_ms:.1f} ratio={ratio:.1f}x agree_max_abs={agree:.3g}",
                  flush=True)
            if not agree <= 1e-3 * min(spacing):
                print(f"# {size}^3: the results DISAGREE (max abs {agree:.3g})")
                ok = False
            if ratio < args.min_ratio:
                print(f"# {size}^3: ratio {ratio:.1f}x is below the target {args.min_ratio:g}x")
                ok = False
            del mask, want, got
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
