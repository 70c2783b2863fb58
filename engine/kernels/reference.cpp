#include "dome/engine/kernels/reference.hpp"

#include <algorithm>
#include <cmath>

namespace dome::ref {

void conv2d(const float* in, int C, int H, int W, const float* w, const float* bias, int O,
            int kernel, int stride, int pad, float* out) {
  const int OH = (H + 2 * pad - kernel) / stride + 1;
  const int OW = (W + 2 * pad - kernel) / stride + 1;
  for (int o = 0; o < O; ++o)
    for (int y = 0; y < OH; ++y)
      for (int x = 0; x < OW; ++x) {
        float sum = 0.f;
        for (int c = 0; c < C; ++c)
          for (int ky = 0; ky < kernel; ++ky) {
            const int iy = y * stride + ky - pad;
            if (iy < 0 || iy >= H) continue;
            for (int kx = 0; kx < kernel; ++kx) {
              const int ix = x * stride + kx - pad;
              if (ix < 0 || ix >= W) continue;
              sum += w[((o * C + c) * kernel + ky) * kernel + kx] * in[(c * H + iy) * W + ix];
            }
          }
        out[(o * OH + y) * OW + x] = sum + bias[o];
      }
}

void maxpool(const float* in, int C, int H, int W, int kernel, int stride, float* out) {
  const int OH = (H - kernel) / stride + 1;
  const int OW = (W - kernel) / stride + 1;
  for (int c = 0; c < C; ++c)
    for (int y = 0; y < OH; ++y)
      for (int x = 0; x < OW; ++x) {
        float m = -INFINITY;
        for (int ky = 0; ky < kernel; ++ky)
          for (int kx = 0; kx < kernel; ++kx)
            m = std::max(m, in[(c * H + y * stride + ky) * W + x * stride + kx]);
        out[(c * OH + y) * OW + x] = m;
      }
}

void fully_connected(const float* x, int M, int K, const float* w, const float* bias, int N,
                     float* y) {
  for (int m = 0; m < M; ++m)
    for (int o = 0; o < N; ++o) {
      float sum = 0.f;
      for (int k = 0; k < K; ++k)
        sum += x[static_cast<long>(m) * K + k] * w[static_cast<long>(o) * K + k];
      y[static_cast<long>(m) * N + o] = sum + bias[o];
    }
}

void relu(float* x, long n) {
  for (long i = 0; i < n; ++i) x[i] = x[i] > 0.f ? x[i] : 0.f;
}

void softmax(float* x, int rows, int n) {
  for (int r = 0; r < rows; ++r) {
    float* row = x + static_cast<long>(r) * n;
    const float m = *std::max_element(row, row + n);
    float sum = 0.f;
    for (int i = 0; i < n; ++i) sum += (row[i] = std::exp(row[i] - m));
    for (int i = 0; i < n; ++i) row[i] /= sum;
  }
}

void sigmoid(float* x, long n) {
  for (long i = 0; i < n; ++i) x[i] = 1.f / (1.f + std::exp(-x[i]));
}

}  // namespace dome::ref
