#!/usr/bin/env python3
"""Writes NIfTI files with nibabel for test_nifti.cpp's cross-check, and what nibabel reads back.

Usage: nifti_cases.py OUTDIR SEED

For NIfTI-1 and NIfTI-2, .nii and .nii.gz, every type volart reads, with random data (floats with
NaN and infinities): an oblique sform (with a different qform, which must lose), a qform-only
file (with qfac -1), a file with neither (placement by pixdim), scaled files (scl_slope and
scl_inter patched into the header after nibabel wrote the raw values), big-endian files, 2-D and
4-D-with-one-volume files. OUTDIR/cases.txt has one case per line:

  file type nx ny nz version compressed big_endian scaled placement tol_abs a00 a01 ... a23

with the 3x4 index-to-world matrix row by row: nibabel's img.affine, except for the "pixdim"
case, where volart follows NIfTI's method 1 (diag(pixdim), origin 0) and nibabel its own
ANALYZE-style centred, x-flipped affine. OUTDIR/<file>.values holds the expected voxels, x
fastest, as little-endian float64: nibabel's get_fdata() (scaled where the file is). tol_abs is
0 for unscaled files (exact), else 1e-6 * (max |raw| * |slope| + |inter|): nibabel may scale in
float32 where volart scales in double.
"""
import gzip
import io
import sys

import nibabel as nib
import numpy as np

TYPES = ["uint8", "int8", "uint16", "int16", "uint32", "int32", "float32", "float64"]


def random_data(rng, dtype, shape):
    dtype = np.dtype(dtype)
    if dtype.kind == "f":
        data = (rng.standard_normal(shape) * 1000).astype(dtype)
        flat = data.reshape(-1)
        if flat.size >= 3:
            flat[rng.integers(flat.size)] = np.nan
            flat[rng.integers(flat.size)] = np.inf
            flat[rng.integers(flat.size)] = -np.inf
        return data
    info = np.iinfo(dtype)
    return rng.integers(info.min, info.max, size=shape, endpoint=True, dtype=dtype)


def oblique_affine(rng):
    # A rotation, unequal spacings and a shear: only an sform can say this.
    angle = rng.uniform(0.2, 1.2)
    c, s = np.cos(angle), np.sin(angle)
    rotation = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ np.array(
        [[1, 0, 0], [0, np.cos(0.4), -np.sin(0.4)], [0, np.sin(0.4), np.cos(0.4)]])
    shear = np.array([[1, 0.3, 0], [0, 1, 0.1], [0, 0, 1]])
    m = np.eye(4)
    m[:3, :3] = rotation @ shear @ np.diag(rng.uniform(0.3, 3.0, 3))
    m[:3, 3] = rng.uniform(-200, 200, 3)
    return m


def rigid_affine(rng, flip):
    angle = rng.uniform(-1, 1)
    c, s = np.cos(angle), np.sin(angle)
    m = np.eye(4)
    m[:3, :3] = np.array([[1, 0, 0], [0, c, -s], [0, s, c]]) @ np.diag(rng.uniform(0.5, 2.5, 3))
    if flip:
        m[:3, 2] *= -1  # a reflection: the qform stores it as qfac -1
    m[:3, 3] = rng.uniform(-100, 100, 3)
    return m


def write(path, image, version, big_endian):
    cls = nib.Nifti1Image if version == 1 else nib.Nifti2Image
    header = image.header
    if big_endian:
        header = header.as_byteswapped(">")
    out = cls(np.asanyarray(image.dataobj), None, header)
    out.header.set_data_dtype(image.get_data_dtype())
    nib.save(out, path)


def patch_scaling(path, slope, inter):
    """Sets scl_slope and scl_inter in the header nibabel wrote, keeping the stored voxels."""
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rb") as f:
        raw = f.read()
    header_class = nib.Nifti1Header if len(raw) >= 4 and raw[:4] in (
        b"\x5c\x01\x00\x00", b"\x00\x00\x01\x5c") else nib.Nifti2Header
    header = header_class.from_fileobj(io.BytesIO(raw))  # as stored (nib.load zeroes vox_offset)
    header["scl_slope"] = slope
    header["scl_inter"] = inter
    block = header.binaryblock
    with opener(path, "wb") as f:
        f.write(block + raw[len(block):])


def main():
    out_dir, seed = sys.argv[1], int(sys.argv[2])
    rng = np.random.default_rng(seed)
    lines = []
    index = 0
    shapes = [(5, 4, 3), (1, 1, 1), (7, 2, 6)]
    for version in (1, 2):
        cls = nib.Nifti1Image if version == 1 else nib.Nifti2Image
        for ext in (".nii", ".nii.gz"):
            for t, dtype in enumerate(TYPES):
                for placement in ("sform", "qform", "pixdim", "scaled", "big", "2d", "4d1"):
                    index += 1
                    shape = shapes[(t + index) % len(shapes)]
                    if placement == "2d":
                        shape = (6, 5)
                    elif placement == "4d1":
                        shape = (3, 4, 2, 1)
                    data = random_data(rng, dtype, shape)
                    sform = oblique_affine(rng)
                    image = cls(data, None)
                    image.header.set_data_dtype(dtype)
                    if placement == "qform":
                        qform = rigid_affine(rng, flip=True)
                        image.header.set_qform(qform, code=1)
                        image.header.set_sform(None, code=0)
                    elif placement == "pixdim":
                        image.header.set_qform(None, code=0)
                        image.header.set_sform(None, code=0)
                        zooms = rng.uniform(0.2, 4.0, len(shape))
                        image.header.set_zooms(tuple(zooms))
                    else:
                        image.header.set_sform(sform, code=2)
                        image.header.set_qform(rigid_affine(rng, flip=False), code=1)
                    big = placement == "big"
                    name = "case%03d_v%d_%s_%s%s" % (index, version, dtype, placement, ext)
                    path = out_dir + "/" + name
                    write(path, image, version, big)
                    slope, inter = 1.0, 0.0
                    if placement == "scaled":
                        slope = float(rng.uniform(0.01, 5.0) * rng.choice([-1, 1]))
                        inter = float(rng.uniform(-1000, 1000))
                        patch_scaling(path, slope, inter)
                    back = nib.load(path)
                    assert back.header.get_data_dtype().str[1:] == np.dtype(dtype).str[1:], name
                    assert back.header.endianness == (">" if big else "<"), name
                    assert np.array_equal(np.asanyarray(back.dataobj.get_unscaled()), data,
                                          equal_nan=True), name
                    if placement == "pixdim":
                        assert back.header["sform_code"] == 0 and back.header["qform_code"] == 0
                        affine = np.eye(4)
                        zooms = list(back.header["pixdim"][1:4])
                        for i in range(3):
                            affine[i, i] = zooms[i] if i < len(shape) else 1.0
                    else:
                        affine = back.affine
                    expected = back.get_fdata(dtype=np.float64)
                    while expected.ndim < 3:
                        expected = expected[..., np.newaxis]
                    expected = expected.reshape(expected.shape[:3])
                    expected.ravel(order="F").astype("<f8").tofile(path + ".values")
                    scaled = placement == "scaled"
                    raw_max = float(np.nanmax(np.abs(data[np.isfinite(data)]))) if scaled else 0
                    tol_abs = 1e-6 * (raw_max * abs(slope) + abs(inter)) if scaled else 0.0
                    nx, ny, nz = expected.shape
                    fields = [name, dtype, nx, ny, nz, version, int(ext == ".nii.gz"), int(big),
                              int(scaled), "pixdim" if placement == "pixdim" else
                              "qform" if placement == "qform" else "sform", repr(tol_abs)]
                    fields += [repr(float(v)) for v in affine[:3, :4].reshape(-1)]
                    lines.append(" ".join(str(f) for f in fields))
    with open(out_dir + "/cases.txt", "w") as f:
        f.write("\n".join(lines) + "\n")
    print("wrote %d NIfTI cases with seed %d" % (len(lines), seed))


if __name__ == "__main__":
    main()
