// f_repaint's parameter block (kernels/image/repaint.cl, host/image/repaint.cpp), one layout for
// C++ and OpenCL C (the VA_ types of render/render_layout.h: 4-byte scalars, vectors first).
#ifndef VOLART_REPAINT_LAYOUT_H
#define VOLART_REPAINT_LAYOUT_H

#include "render/render_layout.h"

typedef struct {
    VA_FLOAT4 paper, ink;  // rgb
    VA_FLOAT4 right, up;   // the view's unit axes, to put T1 onto the image
    VA_FLOAT spacing, length, width, darkness;
    VA_FLOAT density, gamma, max_jump, turn_cos;
    VA_FLOAT turn_sin;
    VA_INT width_px, height_px, cells_x;
    VA_UINT seed;
    VA_INT cells, mask_x, mask_y;  // the blue-noise mask's offset (from the seed)
} RepaintParams;

#endif
