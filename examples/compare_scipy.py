#!/usr/bin/python3
"""Times volart's voxel-mode distance volume against scipy and seung-lab's edt.

For each size (256^3 and 512^3 by default), bench_distance makes its synthetic input (metaballs,
fixed seed, spacing 1), times DistanceVolume on it (the kernel alone, the input already on the
device, median of its --volart-iters launches) and writes the input and its result. On the same
input, in the same run, this script then times

  - the whole `volart distance IN.nrrd --iso ISO --mode voxel -o OUT.nrrd [--device DEV]` process
    (start-up, device and kernel set-up, reading, conversion, the transform, writing), as the
    wall time of a subprocess, with the environment's POCL_CACHE_DIR (one warm-up run first, so
    that PoCL's kernel cache is warm);
  - scipy.ndimage.distance_transform_edt(~mask, sampling=spacing) (one thread);
  - edt.edt(~mask, anisotropy=spacing, black_border=False, parallel=--threads) (default 2);

both peers measure each outside voxel's distance to the nearest inside voxel centre (0 inside),
like volart's voxel mode, with the spacing in the array's axis order (z, y, x). Each round runs,
after a warm-up of each, one bench run, one volart process, one scipy run and one edt run, so
that other load on the machine weighs on all alike; the reported figures are medians over the
rounds. Before the first size, edt and scipy are compared on a small anisotropic mask (so that
the order of the anisotropy is checked, which the synthetic input's spacing 1 cannot show).

It prints the lines of bench_distance, `# ...` progress lines, and one line per size:

  compare=edt size=256^3 volart_kernel_ms=... volart_cpu_ms=... volart_process_ms=...
  scipy_ms=... edt_ms=... edt_threads=2 kernel_over_scipy=...x process_over_edt=...
  agree_max_abs=...

(on one line). kernel_over_scipy is scipy's time over the kernel's (a speed-up); process_over_edt
is the whole volart process's time over edt's computation alone (below 1: the process is faster);
agree_max_abs is the largest difference between scipy's result and any of volart's kernel,
volart's process and edt (per peer in a `#` line). `# target ...` lines say whether the kernel is
at least --min-ratio (50) times faster than scipy and whether the process beats edt.

Exit status: 1 if a result disagrees with scipy's (by more than 1e-3 of the smallest spacing, or
in which voxels are finite); 1 if a target is missed only with --require-targets.

The peers: Debian's python3-scipy and python3-numpy (installed with apt-get, as root, if
missing), and edt from PyPI, installed by this script (never at build time) when `import edt`
fails: into the virtual environment ~/.cache/volart/bench-venv, made with
`/usr/bin/python3 -m venv --system-site-packages` (Debian's numpy and scipy stay visible;
python3-venv is installed with apt-get, as root, if missing) and `pip install edt`, with numpy
held at the system's version; the script then runs itself again under that environment's python.

Usage: examples/compare_scipy.py [--bench PATH] [--volart PATH] [--sizes 256 512] [--iso 0.5]
       [--device SEL] [--threads 2] [--repeats 5 3] [--min-ratio 50] [--require-targets]
  e.g. POCL_CACHE_DIR=build/pocl-cache examples/compare_scipy.py --sizes 256
"""

import argparse
import glob
import importlib
import importlib.metadata
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

VENV = os.path.expanduser("~/.cache/volart/bench-venv")


def ensure_scipy():
    try:
        importlib.import_module("numpy")
        importlib.import_module("scipy.ndimage")
    except ImportError:
        print("compare_scipy: scipy is missing: installing python3-scipy python3-numpy with "
              "apt-get", flush=True)
        if os.geteuid() != 0:
            sys.exit("compare_scipy: not root; run: apt-get install python3-scipy python3-numpy")
        subprocess.run(["apt-get", "install", "-y", "python3-scipy", "python3-numpy"],
                       check=True, env=dict(os.environ, DEBIAN_FRONTEND="noninteractive"))


def ensure_edt():
    """Imports edt, or installs it into VENV and runs this script again under VENV's python."""
    try:
        importlib.import_module("edt")
        return
    except ImportError:
        pass
    python = os.path.join(VENV, "bin", "python3")
    if os.path.realpath(sys.prefix) == os.path.realpath(VENV):
        sys.exit(f"compare_scipy: edt still does not import under {python}; remove {VENV} and "
                 "run again")
    installed = os.path.exists(python) and subprocess.run(
        [python, "-c", "import edt"], stderr=subprocess.DEVNULL).returncode == 0
    if not installed:
        print(f"compare_scipy: edt is missing: installing it from PyPI into {VENV}", flush=True)
        if subprocess.run(["/usr/bin/python3", "-c", "import ensurepip"],
                          stderr=subprocess.DEVNULL).returncode != 0:
            if os.geteuid() != 0:
                sys.exit("compare_scipy: /usr/bin/python3 has no venv module; not root; run: "
                         "apt-get install python3-venv")
            print("compare_scipy: installing python3-venv with apt-get", flush=True)
            subprocess.run(["apt-get", "install", "-y", "python3-venv"], check=True,
                           env=dict(os.environ, DEBIAN_FRONTEND="noninteractive"))
        subprocess.run(["/usr/bin/python3", "-m", "venv", "--system-site-packages", "--clear",
                        VENV], check=True)
        # Hold numpy at the system's version (Debian's scipy is built against it): pip is not to
        # shadow it in the environment with another one.
        numpy = subprocess.run([python, "-c", "import numpy; print(numpy.__version__)"],
                               check=True, capture_output=True, text=True).stdout.strip()
        subprocess.run([python, "-m", "pip", "install", "edt", f"numpy=={numpy}"], check=True)
    sys.stdout.flush()
    os.execv(python, [python, os.path.abspath(__file__)] + sys.argv[1:])


def find_built(relative, option):
    """The newest build*/RELATIVE of this checkout."""
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    found = glob.glob(os.path.join(root, "build*", relative))
    if not found:
        sys.exit(f"compare_scipy: no build*/{relative} here; build it or pass {option}")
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


def time_process(volart, inp, out, size, args, label):
    """One whole `volart distance` process: its wall ms."""
    command = [volart, "distance", inp, "--iso", str(args.iso), "--mode", "voxel", "-o", out]
    if args.device:
        command += ["--device", args.device]
    start = time.perf_counter()
    result = subprocess.run(command, capture_output=True, text=True)
    ms = (time.perf_counter() - start) * 1e3
    if result.returncode != 0:
        sys.exit(f"compare_scipy: {' '.join(command)} failed:\n{result.stdout}{result.stderr}")
    print(f"# volart distance {size}^3 {label}: {ms:.0f} ms", flush=True)
    return ms


def time_scipy(mask, spacing, size, label):
    """One scipy run: ms and the result."""
    import scipy.ndimage
    start = time.perf_counter()
    result = scipy.ndimage.distance_transform_edt(~mask, sampling=spacing[::-1])  # z, y, x
    ms = (time.perf_counter() - start) * 1e3
    print(f"# scipy {size}^3 {label}: {ms:.0f} ms", flush=True)
    return ms, result


def run_edt(mask, spacing, threads):
    """edt's distance of each outside voxel to the nearest inside voxel centre (0 inside)."""
    import edt
    # ~mask is C-ordered z-y-x; edt takes the anisotropy in the array's axis order, and without
    # black_border the volume's faces are not background (as in scipy).
    return edt.edt(~mask, anisotropy=tuple(spacing[::-1]), black_border=False, parallel=threads)


def time_edt(mask, spacing, size, threads, label):
    """One edt run: ms and the result."""
    start = time.perf_counter()
    result = run_edt(mask, spacing, threads)
    ms = (time.perf_counter() - start) * 1e3
    print(f"# edt {size}^3 {label}: {ms:.0f} ms", flush=True)
    return ms, result


def difference(got, want):
    """Largest absolute difference, infinite if they are finite in different voxels."""
    import numpy as np
    if got.shape != want.shape:
        return float("inf")
    finite = np.isfinite(want)
    if not np.array_equal(finite, np.isfinite(got)):
        return float("inf")
    return float(np.max(np.abs(got[finite].astype(np.float64) - want[finite]), initial=0.0))


def check_edt_anisotropy(threads):
    """edt against scipy on a small random mask with three different spacings (x, y, z)."""
    import numpy as np
    mask = np.random.default_rng(7).random((20, 24, 28)) < 0.01  # z, y, x
    spacing = [0.7, 1.3, 2.1]  # x, y, z
    import scipy.ndimage
    want = scipy.ndimage.distance_transform_edt(~mask, sampling=spacing[::-1])
    agree = difference(run_edt(mask, spacing, threads), want)
    print(f"# check: edt against scipy at 28x24x20, spacing {spacing}: max_abs={agree:.3g}",
          flush=True)
    return agree <= 1e-3 * min(spacing)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bench", help="bench_distance executable (default: newest build*/)")
    parser.add_argument("--volart", help="volart executable (default: newest build*/)")
    parser.add_argument("--sizes", type=int, nargs="+", default=[256, 512])
    parser.add_argument("--iso", type=float, default=0.5)
    parser.add_argument("--device", default="", help="for bench_distance and volart")
    parser.add_argument("--threads", type=int, default=2, help="edt's parallel=")
    parser.add_argument("--volart-iters", type=int, default=5, help="per bench run")
    parser.add_argument("--volart-warmup", type=int, default=1, help="per bench run")
    parser.add_argument("--warmup", "--scipy-warmup", dest="warmup", type=int, default=1,
                        help="untimed runs of scipy, edt and the volart process before the rounds")
    parser.add_argument("--repeats", "--scipy-repeats", dest="repeats", type=int, nargs="+",
                        default=[5, 3], help="rounds (bench run, volart process, scipy run, edt "
                        "run) per size; the last value for further sizes")
    parser.add_argument("--min-ratio", type=float, default=50.0,
                        help="target: kernel_over_scipy at least this")
    parser.add_argument("--require-targets", action="store_true",
                        help="exit 1 if a target is missed (by default only reported)")
    parser.add_argument("--keep", help="folder for the inputs and results (default: temporary)")
    args = parser.parse_args()

    ensure_scipy()
    ensure_edt()
    import numpy as np
    import scipy
    import edt
    bench = args.bench or find_built(os.path.join("examples", "bench_distance"), "--bench")
    volart = args.volart or find_built("volart", "--volart")
    print(f"# bench: {bench}")
    print(f"# volart: {volart}")
    print(f"# POCL_CACHE_DIR: {os.environ.get('POCL_CACHE_DIR', '(unset: PoCL default)')}")
    print(f"# python {sys.version.split()[0]} ({sys.executable}), scipy {scipy.__version__}, "
          f"numpy {np.__version__}, edt {importlib.metadata.version('edt')} "
          f"({os.path.dirname(edt.__file__)}), edt threads {args.threads}", flush=True)
    ok = check_edt_anisotropy(args.threads)
    if not ok:
        print("# edt DISAGREES with scipy on the anisotropic check")
    targets_met = True
    with tempfile.TemporaryDirectory(prefix="volart-edt-") as scratch:
        folder = args.keep or scratch
        os.makedirs(folder, exist_ok=True)
        for n, size in enumerate(args.sizes):
            repeats = args.repeats[min(n, len(args.repeats) - 1)]
            _, inp, out = run_bench(bench, size, args, folder, write_input=True)  # warm-up
            cli_out = os.path.join(folder, f"process_{size}.nrrd")
            volume, spacing = read_nrrd(inp)
            mask = volume >= np.float32(args.iso)
            del volume
            print(f"# {size}^3: {mask.mean() * 100:.1f}% inside, spacing {spacing}", flush=True)
            for i in range(args.warmup):
                time_process(volart, inp, cli_out, size, args, "warm-up")
                time_scipy(mask, spacing, size, "warm-up")
                time_edt(mask, spacing, size, args.threads, "warm-up")
            kernel, cpu, process, scipy_times, edt_times = [], [], [], [], []
            for i in range(repeats):
                label = f"run {i + 1}/{repeats}"
                (median, cpu_ms), _, _ = run_bench(bench, size, args, folder, write_input=False)
                kernel.append(median)
                cpu.append(cpu_ms)
                process.append(time_process(volart, inp, cli_out, size, args, label))
                ms, want = time_scipy(mask, spacing, size, label)
                scipy_times.append(ms)
                ms, edt_result = time_edt(mask, spacing, size, args.threads, label)
                edt_times.append(ms)
            kernel_ms = statistics.median(kernel)
            process_ms = statistics.median(process)
            scipy_ms = statistics.median(scipy_times)
            edt_ms = statistics.median(edt_times)
            agree = {"kernel": difference(read_nrrd(out)[0], want),
                     "process": difference(read_nrrd(cli_out)[0], want),
                     "edt": difference(edt_result, want)}
            worst = max(agree.values())
            kernel_over_scipy = scipy_ms / kernel_ms
            process_over_edt = process_ms / edt_ms
            print(f"compare=edt size={size}^3 volart_kernel_ms={kernel_ms:.1f} "
                  f"volart_cpu_ms={statistics.median(cpu):.1f} "
                  f"volart_process_ms={process_ms:.1f} scipy_ms={scipy_ms:.1f} "
                  f"edt_ms={edt_ms:.1f} edt_threads={args.threads} "
                  f"kernel_over_scipy={kernel_over_scipy:.1f}x "
                  f"process_over_edt={process_over_edt:.2f} agree_max_abs={worst:.3g}",
                  flush=True)
            print(f"# {size}^3 max abs difference from scipy: "
                  + ", ".join(f"{k} {v:.3g}" for k, v in agree.items()))
            for name, value in agree.items():
                if not value <= 1e-3 * min(spacing):
                    print(f"# {size}^3: {name} DISAGREES with scipy (max abs {value:.3g})")
                    ok = False
            met = kernel_over_scipy >= args.min_ratio
            targets_met &= met
            print(f"# target {size}^3 kernel at least {args.min_ratio:g}x scipy: "
                  f"{'met' if met else 'MISSED'} ({kernel_over_scipy:.1f}x)")
            met = process_over_edt < 1
            targets_met &= met
            print(f"# target {size}^3 whole volart process faster than edt's computation "
                  f"({args.threads} threads): {'met' if met else 'MISSED'} "
                  f"({process_ms:.0f} ms against {edt_ms:.0f} ms, {process_over_edt:.2f})",
                  flush=True)
            del mask, want, edt_result
    if not targets_met:
        print("# targets missed" + (" (--require-targets: exit 1)" if args.require_targets
                                    else " (reported only; --require-targets makes it fail)"))
    return 0 if ok and (targets_met or not args.require_targets) else 1


if __name__ == "__main__":
    sys.exit(main())
