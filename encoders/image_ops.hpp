// The image steps GPD applies after filling cells, written for the encoders'
// padded float planes: 3x3 dilation (OpenCV's cv::dilate with a 3x3 rectangle:
// border pixels use the neighbours that exist) and min-max scaling to 0..255
// with the arithmetic of cv::normalize(NORM_MINMAX, CV_32F) followed by
// convertTo(CV_8U, 255) (float scale, round half to even, saturate).
#pragma once

#include <cstdint>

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

// Some kernels below write their output with streaming stores (said where
// they do), which are weakly ordered: the caller makes them visible to other
// threads with store_fence() (an sfence) before it hands the output on, once
// per batch of work rather than once per plane (each fence waits for the
// write-combining buffers to drain).
void store_fence();

// A rectangle of pixels, inclusive bounds.
struct Box {
  int r0, r1, c0, c1;
};

// dilate3x3 + minmax_to_255 for `count` planes scaled jointly, when every
// non-zero input pixel lies inside `touched`: only the touched box grown by one
// pixel is computed, the rest of `out` is set to zero. Same results as the
// two full-image functions. known_max >= 0: the largest input value (saves a
// pass when the grown box is not the whole image). Input values must be >= 0.
// Streaming stores when count <= 3, every out[k] is 64-byte aligned and the
// planes a whole number of vectors (and fit the kernel's scratch).
void dilate_scale(const float* const* in, int count, int size, const Box& touched,
                  float* const* out, float known_max = -1.f);

// The 8-bit path of dilate_scale for one plane. The min-max scaling is a
// non-decreasing function of each pixel, so it commutes with the dilation (a
// max): the non-zero cells are scaled first and the dilation runs on bytes,
// 64 pixels a vector. The results are those of dilate_scale whenever
// u8_applies (then the minimum is 0: some pixel outside the grown box stays
// 0, and the maximum is the largest cell value).
//
// An 8-bit plane is padded like the float ones, with rows of 64 bytes
// (kU8PlaneBytes in all: the rows read plus one that whole-vector loads
// reach into); it is all zero except for the touched cells, and the kernels
// that read it leave it all zero again. Byte outputs are size x size (stride
// size) with 64 bytes of slack after them.
constexpr int kMaxU8Size = 62;  // size + 2 <= 64
constexpr int kU8PlaneBytes = 64 * 66;
bool u8_applies(int size, const Box& touched);
// The other case where the minimum is known to be 0: the n touched cells,
// given as padded positions (row + 1) * 64 + col + 1, leave some pixel whose
// whole 3x3 neighbourhood is untouched (its dilated value is 0). size <=
// kMaxU8Size.
bool has_untouched_neighbourhood(const int32_t* pos, int n, int size);
// The same question for a padded float plane (as dilate_scale's, values >=
// 0): does some pixel's whole 3x3 neighbourhood hold only zeros, so that its
// dilated value, the minimum, is 0? size <= kMaxU8Size.
bool has_zero_neighbourhood(const float* plane, int size);
// `in`: a padded float plane as dilate_scale's, zero outside `touched`, with
// values in [0, known_max]; it is cleared (every float it read is 0 after).
void dilate_scale_u8(float* in, int size, const Box& touched, float known_max, uint8_t* plane,
                     uint8_t* out);
// dilate_scale_u8 of the padded plane max(top - mean, 0) without making it:
// mean holds the cells of rows t.r0..t.r1, columns t.c0..t.c1 (cell (y, x)
// at (y - t.r0) * size + x - t.c0; +inf for an empty cell), the others are
// empty; known_max is the plane's largest value. `plane` and `out` as
// dilate_scale_u8's.
void means_scale_u8(const float* mean, int size, const Box& t, float top, float known_max,
                    uint8_t* plane, uint8_t* out);
// Up to four channels at once, packed in 32-bit pixels (channel k in byte
// k, the others 0): a packed plane has rows of 64 pixels (kPackedPlaneWords
// in all) and follows the 8-bit planes' rules; dilation is per byte.
constexpr int kPackedPlaneWords = 64 * 66;
// out[t] = sum over k < count of (v[k][t] scaled as dilate_scale scales
// [0, top[k]] to 0..255) << 8k.
void scale_pack(const float* const* v, const float* top, int count, int n, uint32_t* out);
void dilate_packed(uint32_t* plane, int size, const Box& touched, uint32_t* out);
// out[k][i] = byte k of in[i] as a float, k < count (streaming stores when
// every out[k] is 64-byte aligned and n a whole number of vectors).
void unpack_to_float(const uint32_t* in, int n, int count, float* const* out);
// out[i] = in[i] as a float (streaming stores when out is 64-byte aligned and
// n a whole number of vectors).
void u8_to_float(const uint8_t* in, int n, float* out);
// out[i] = median of a[i], b[i], c[i].
void median3_u8(const uint8_t* a, const uint8_t* b, const uint8_t* c, int n, uint8_t* out);

// The kernels compiled for one instruction set (image_ops_kernels.inc and
// image_ops_u8_kernels.inc: the same loops for baseline x86-64, AVX2 and
// AVX-512, the same bits); the functions above use the ones of active_isa().
struct ImageKernels {
  void (*dilate_scale)(const float* const* in, int count, int size, const Box& touched,
                       float* const* out, float known_max);
  void (*dilate_scale_u8)(float* in, int size, const Box& touched, float known_max, uint8_t* plane,
                          uint8_t* out);
  void (*u8_to_float)(const uint8_t* in, int n, float* out);
  void (*median3_u8)(const uint8_t* a, const uint8_t* b, const uint8_t* c, int n, uint8_t* out);
  void (*scale_pack)(const float* const* v, const float* top, int count, int n, uint32_t* out);
  void (*dilate_packed)(uint32_t* plane, int size, const Box& touched, uint32_t* out);
  void (*unpack_to_float)(const uint32_t* in, int n, int count, float* const* out);
  bool (*has_zero_neighbourhood)(const float* plane, int size);
  void (*means_scale_u8)(const float* mean, int size, const Box& t, float top, float known_max,
                         uint8_t* plane, uint8_t* out);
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
