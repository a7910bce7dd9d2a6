"""The OpenVDB peer of test_vdb.cpp, through Debian's python3-openvdb (module pyopenvdb).

  vdb_cases.py write DIR SEED
      Writes DIR/peer.vdb: a vec3s grid "color" first (so a reader taking the first float grid
      must pass it), a float fog volume "density" and a float grid "temperature" whose active
      voxels start at a negative index, with random values (many exactly 0) and an affine
      transform (voxel size, rotation, translation), plus DIR/<grid>.txt (active bounding box,
      then the world positions of index (0,0,0), (1,0,0), (0,1,0), (0,0,1)) and DIR/<grid>.f32
      (the dense values over the active box, x fastest, float32). Also the error cases
      DIR/only_vec3.vdb (grids "color" vec3s and "mask" bool) and DIR/empty.vdb (a float grid
      "density" with no active voxels).
  vdb_cases.py check FILE DIR
      Checks FILE, written by volart's WriteVdb, against DIR/expected.txt (one line per grid:
      name, class, volart_channel, nx ny nz, then the 16 numbers of the index -> world matrix,
      volart's glm order) and DIR/<channel>.f32 (each channel dense, x fastest): grid names,
      classes, metadata, the transform at the box corners, and every voxel's value exactly.
Prints what it did; exits non-zero on the first mismatch.
"""
import sys

import numpy as np
import pyopenvdb as vdb


def dense_to_grid_order(values, size):
    """x-fastest flat values -> an array indexed [x, y, z], as pyopenvdb's copy*Array take."""
    return values.reshape(size[2], size[1], size[0]).transpose(2, 1, 0)


def random_values(rng, shape):
    values = rng.uniform(-2.0, 3.0, shape).astype(np.float32)
    values[rng.random(shape) < 0.6] = 0.0  # many exact zeros: not stored
    return values


def write(out, seed):
    rng = np.random.default_rng(seed)
    angle = rng.uniform(0.0, 2.0 * np.pi)
    c, s = np.cos(angle), np.sin(angle)
    voxel = rng.uniform(0.2, 2.0)
    rotation = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])  # rows: images of i, j, k
    matrix = np.eye(4)
    matrix[:3, :3] = voxel * rotation
    matrix[3, :3] = rng.uniform(-10.0, 10.0, 3)
    transform = vdb.createLinearTransform(matrix.tolist())

    grids = []
    color = vdb.Vec3SGrid()
    color.name = "color"
    color.copyFromArray(rng.uniform(0.0, 1.0, (4, 5, 6, 3)).astype(np.float32))
    color.transform = transform
    grids.append(color)
    for name, start, size in (("density", (0, 0, 0), (7, 9, 11)),
                              ("temperature", (-5, 3, -2), (6, 4, 5))):
        values = random_values(rng, size)
        # Non-zero corners, so the active box is the whole array.
        for corner in ((0, 0, 0), tuple(n - 1 for n in size)):
            values[corner] = 1.5
        grid = vdb.FloatGrid()
        grid.name = name
        grid.copyFromArray(values, ijk=start, tolerance=0)
        grid.transform = transform
        if name == "density":
            grid.gridClass = vdb.GridClass.FOG_VOLUME
        grids.append(grid)
        lo, hi = grid.evalActiveVoxelBoundingBox()
        assert tuple(lo) == start and tuple(hi) == tuple(a + n - 1 for a, n in zip(start, size))
        with open(f"{out}/{name}.txt", "w") as f:
            f.write(" ".join(map(str, list(lo) + list(hi))) + "\n")
            for ijk in ((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)):
                f.write(" ".join(repr(v) for v in transform.indexToWorld(ijk)) + "\n")
        values.transpose(2, 1, 0).astype("<f4").tofile(f"{out}/{name}.f32")
    vdb.write(f"{out}/peer.vdb", grids=grids, metadata={"creator": "vdb_cases.py"})

    mask = vdb.BoolGrid()
    mask.name = "mask"
    mask.copyFromArray(np.ones((2, 2, 2), dtype=bool))
    vdb.write(f"{out}/only_vec3.vdb", grids=[color, mask])
    empty = vdb.FloatGrid()
    empty.name = "density"
    vdb.write(f"{out}/empty.vdb", grids=[empty])

    # The tree shapes volart's layout walk must follow: tiles at the internal levels (a filled
    # box), root children far apart, and a float grid saved as half floats.
    tiles = vdb.FloatGrid()
    tiles.name = "tiles"
    tiles.fill((100, 100, 100), (400, 300, 260), 0.5)
    for ijk, value in (((0, 0, 0), 1.0), ((5000, 3, -4000), 2.0), ((-70, 8, 9), 3.0)):
        tiles.getAccessor().setValueOn(ijk, value)
    half = vdb.FloatGrid()
    half.name = "half"
    half.fill((0, 0, 0), (20, 20, 20), 0.25)
    half.getAccessor().setValueOn((3, 3, 3), 7.0)
    half.getAccessor().setValueOn((30, 3, 3), -1.5)
    half.saveFloatAsHalf = True
    vdb.write(f"{out}/shapes.vdb", grids=[tiles, half])
    print(f"wrote {out}/peer.vdb (seed {seed}, voxel size {voxel:.6g}, angle {angle:.6g})")


def fail(message):
    print("MISMATCH:", message)
    sys.exit(1)


def check(path, side):
    grids, metadata = vdb.readAll(path)
    by_name = {g.name: g for g in grids}
    print("grids:", [(g.name, g.valueTypeName, str(g.gridClass)) for g in grids])
    print("file metadata:", metadata)
    if "volart_command" not in metadata:
        fail("no file metadata 'volart_command'")
    lines = open(f"{side}/expected.txt").read().split("\n")
    expected_names = []
    for line in filter(None, lines):
        fields = line.split()
        name, grid_class, channel = fields[0], fields[1].replace("+", " "), fields[2].replace("+", " ")
        size = tuple(int(v) for v in fields[3:6])
        m = np.array([float(v) for v in fields[6:22]]).reshape(4, 4)  # glm: m[column][row]
        expected_names.append(name)
        if name not in by_name:
            fail(f"no grid '{name}' in {sorted(by_name)}")
        grid = by_name[name]
        if str(grid.gridClass) != grid_class:
            fail(f"grid '{name}': class {grid.gridClass}, expected {grid_class}")
        if grid["volart_channel"] != channel:
            fail(f"grid '{name}': volart_channel '{grid['volart_channel']}', expected '{channel}'")
        for ijk in ((0, 0, 0), (size[0] - 1, 0, 0), (0, size[1] - 1, 0), (0, 0, size[2] - 1),
                    tuple(n - 1 for n in size)):
            want = m[3, :3] + sum(ijk[a] * m[a, :3] for a in range(3))
            got = np.array(grid.transform.indexToWorld(ijk))
            if np.max(np.abs(got - want)) > 1e-5 * max(1.0, np.max(np.abs(want))):
                fail(f"grid '{name}': index {ijk} at {got}, expected {want}")
        if grid.valueTypeName == "vec3s":
            got = np.zeros(size + (3,), dtype=np.float32)
            grid.copyToArray(got)
            for k, channel_name in enumerate(channel.split()):
                want = dense_to_grid_order(np.fromfile(f"{side}/{channel_name}.f32", "<f4"), size)
                if not np.array_equal(got[..., k], want):
                    fail(f"grid '{name}' component {k}: values differ")
        else:
            got = np.zeros(size, dtype=np.float32)
            grid.copyToArray(got)
            want = dense_to_grid_order(np.fromfile(f"{side}/{channel}.f32", "<f4"), size)
            if not np.array_equal(got, want, equal_nan=True):
                bad = np.argwhere(got != want)
                fail(f"grid '{name}': {len(bad)} voxels differ, first {tuple(bad[0])}")
            stored = grid.activeVoxelCount()
            nonzero = int(np.count_nonzero(want))
            if stored != nonzero:
                fail(f"grid '{name}': {stored} active voxels, expected {nonzero} (the non-zero ones)")
        print(f"grid '{name}' ok: {grid.activeVoxelCount()} active voxels of {np.prod(size)}")
    if sorted(expected_names) != sorted(by_name):
        fail(f"grids {sorted(by_name)}, expected {sorted(expected_names)}")


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "write":
        write(sys.argv[2], int(sys.argv[3]))
    elif len(sys.argv) == 4 and sys.argv[1] == "check":
        check(sys.argv[2], sys.argv[3])
    else:
        sys.exit(__doc__)
