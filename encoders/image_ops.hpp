// The image steps GPD applies after filling cells, written for the encoders'
// padded float planes: 3x3 dilation (OpenCV's cv::dilate with a 3x3 rectangle:
// border pixels use the neighbours that exist) and min-max scaling to 0..255
// with the arithmetic of cv::normalize(NORM_MINMAX, CV_32F) followed by
// convertTo(CV_8U, 255) (float scale, round half to even, saturate).
#pragma once

#include "dome/engine/isa.hpp"

namespace dome::image_ops {

// in: (size+2) x (size+2) plane, row stride size+2, with a zero border and
// values >= 0 (so the zero border never wins); out: size x size, stride size.
void dilate3x3(const float* in, int size, float* out);

// Joint min-max scaling of `count` planes of `pixels` floats each, in place,
// to the integer values 0..255 (as floats). If max == min all become 0.
void minmax_to_255(float* const* planes, int count, int pixels);

}  // namespace dome::image_ops

namespace dome::image_ops {

// A rectangle of pixels, inclusive bounds.
struct Box {
  int r0, r1, c0, c1;
};

// dilate3x3 + minmax_to_255 for `count` planes scaled jointly, when every
// non-zero input pixel lies inside `touched`: only the touched box grown by one
// pixel is computed, the rest of `out` is set to zero. Same results as the
// two full-image functions. known_max >= 0: the largest input value (saves a
// pass when the grown box is not the whole image). Input values must be >= 0.
void dilate_scale(const float* const* in, int count, int size, const Box& touched,
                  float* const* out, float known_max = -1.f);

// dilate_scale compiled for one instruction set (image_ops_kernels.inc: the
// same loops for baseline x86-64, AVX2 and AVX-512, the same bits);
// dilate_scale above uses the one of active_isa().
struct ImageKernels {
  void (*dilate_scale)(const float* const* in, int count, int size, const Box& touched,
                       float* const* out, float known_max);
};
const ImageKernels& image_kernels(Isa isa);

namespace scalar_kernels {
const ImageKernels& kernels();
}
namespace avx2_kernels {
const ImageKernels& kernels();
}
namespace avx512_kernels {
const ImageKernels& kernels();
}

}  // namespace dome::image_ops
