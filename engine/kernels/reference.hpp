// Plain reference kernels: the definition of every operation, written for
// clarity, used as the scalar ISA path and as the twin every SIMD kernel is
// tested against. All tensors are dense row-major; images are C x H x W.
#pragma once

namespace dome::ref {

// out[o][y][x] = bias[o] + sum_{c,ky,kx} w[o][c][ky][kx] *
//                in[c][y*stride + ky - pad][x*stride + kx - pad]  (zero outside)
void conv2d(const float* in, int C, int H, int W, const float* w, const float* bias, int O,
            int kernel, int stride, int pad, float* out);
// Max over kernel x kernel windows (no padding); OH = (H - k) / s + 1.
void maxpool(const float* in, int C, int H, int W, int kernel, int stride, float* out);
// y[m][o] = bias[o] + sum_k x[m][k] * w[o][k]   (w is OI: out x in)
void fully_connected(const float* x, int M, int K, const float* w, const float* bias, int N,
                     float* y);
void relu(float* x, long n);
// Softmax over each row of length n (max-subtracted).
void softmax(float* x, int rows, int n);
void sigmoid(float* x, long n);

}  // namespace dome::ref
