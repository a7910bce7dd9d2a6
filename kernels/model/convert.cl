// Converts an uploaded grid of SRC_T voxels (native byte order) to float. SRC_T is set at build
// time (char, uchar, short, ushort, int, uint, float); doubles are converted on the host because
// fp64 is optional in OpenCL 1.2.
__kernel void convert_to_float(__global const SRC_T* src, __global float* dst, ulong count) {
    const size_t i = get_global_id(0);
    if (i >= count) return;
    dst[i] = convert_float(src[i]);
}
