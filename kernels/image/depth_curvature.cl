// The curvatures of the depth buffer along the image's rows and columns (Treavett and Chen 2000's
// image-space curvatures): per pixel and axis, with z the depth, z- and z+ the depths `spacing`
// pixels either side and w their world distance at that depth, kappa = z'' / (1 + z'^2)^(3/2),
// z' = (z+ - z-) / (2 w), z'' = (z+ - 2 z + z-) / w^2; 0 where the pixel or a neighbour shows
// nothing, within `spacing` of the image's edge and across a depth jump of more than `max_jump`
// times the depth.
// include/volart/image_passes.hpp (DepthCurvature) documents it.
inline float depth_curvature(float z, float lo, float hi, float w, float max_jump) {
    if (isinf(z) || isinf(lo) || isinf(hi) || fabs(lo - z) > max_jump * z ||
        fabs(hi - z) > max_jump * z)
        return 0.0f;
    const float d1 = (hi - lo) / (2.0f * w), d2 = (hi - 2.0f * z + lo) / (w * w);
    const float s = 1.0f + d1 * d1;
    return d2 / (s * sqrt(s));
}

__kernel void depth_curvature_pass(__global const float* depth, int width, int height,
                                   int perspective, float pixel, int spacing, float max_jump,
                                   __global float* curv) {
    const int x = get_global_id(0), y = get_global_id(1);
    if (x >= width || y >= height) return;
    const size_t i = (size_t)y * (size_t)width + (size_t)x;
    const float z = depth[i];
    const int k = spacing;
    const float w = (float)k * (perspective ? pixel * z : pixel);
    const size_t column = (size_t)k, row = (size_t)k * (size_t)width;
    const float h = x >= k && x + k < width
                        ? depth_curvature(z, depth[i - column], depth[i + column], w, max_jump)
                        : 0.0f;
    const float v = y >= k && y + k < height
                        ? depth_curvature(z, depth[i - row], depth[i + row], w, max_jump)
                        : 0.0f;
    vstore2((float2)(h, v), i, curv);
}
