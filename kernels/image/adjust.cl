// Colour adjustments of a pixel's first TONES of CHANNELS channels (build options): contrast
// about mid-grey and brightness, then (TONES 3) saturation about the luminance, then gamma on
// positive values. include/volart/image_passes.hpp (Adjust) documents it.
__kernel void adjust(__global float* buffer, int pixels, float brightness, float contrast,
                     float saturation, float inv_gamma) {
    const int i = get_global_id(0);
    if (i >= pixels) return;
    __global float* p = buffer + (size_t)i * CHANNELS;
    float v[TONES];
    for (int c = 0; c < TONES; ++c) v[c] = (p[c] - 0.5f) * contrast + 0.5f + brightness;
#if TONES == 3
    const float l = 0.2126f * v[0] + 0.7152f * v[1] + 0.0722f * v[2];
    for (int c = 0; c < 3; ++c) v[c] = l + saturation * (v[c] - l);
#endif
    for (int c = 0; c < TONES; ++c) p[c] = v[c] > 0.0f ? pow(v[c], inv_gamma) : v[c];
}
