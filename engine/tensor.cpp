#include "dome/engine/tensor.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <new>

#include "dome/engine/error.hpp"

namespace dome {

std::string shape_to_string(const Shape& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i) s += ", ";
    s += std::to_string(shape[i]);
  }
  return s + "]";
}

size_t shape_elements(const Shape& shape) {
  size_t n = 1;
  for (int d : shape) {
    if (d < 0) throw Error("negative dimension in shape " + shape_to_string(shape));
    n *= static_cast<size_t>(d);
  }
  return n;
}

Tensor::Tensor(Shape shape) { resize(shape); }

Tensor::~Tensor() { release(); }

Tensor::Tensor(const Tensor& other) {
  resize(other.shape_);
  if (size_) std::memcpy(data_, other.data_, size_ * sizeof(float));
}

Tensor& Tensor::operator=(const Tensor& other) {
  if (this != &other) {
    resize(other.shape_);
    if (size_) std::memcpy(data_, other.data_, size_ * sizeof(float));
  }
  return *this;
}

Tensor::Tensor(Tensor&& other) noexcept
    : shape_(std::move(other.shape_)),
      size_(other.size_),
      capacity_(other.capacity_),
      data_(other.data_) {
  other.size_ = other.capacity_ = 0;
  other.data_ = nullptr;
  other.shape_.clear();
}

Tensor& Tensor::operator=(Tensor&& other) noexcept {
  if (this != &other) {
    release();
    shape_ = std::move(other.shape_);
    size_ = other.size_;
    capacity_ = other.capacity_;
    data_ = other.data_;
    other.size_ = other.capacity_ = 0;
    other.data_ = nullptr;
    other.shape_.clear();
  }
  return *this;
}

void Tensor::resize(const Shape& shape) {
  const size_t n = shape_elements(shape);
  if (n > capacity_ || data_ == nullptr) allocate(n);
  shape_ = shape;
  size_ = n;
  // Keep the slack after the new end zeroed: kernels may read it.
  std::memset(data_ + size_, 0, kSlackFloats * sizeof(float));
}

void Tensor::resize(std::initializer_list<int> dims) {
  size_t n = 1;
  for (int d : dims) {
    if (d < 0) throw Error("negative dimension in tensor resize");
    n *= static_cast<size_t>(d);
  }
  if (n > capacity_ || data_ == nullptr) allocate(n);
  shape_.assign(dims.begin(), dims.end());
  size_ = n;
  std::memset(data_ + size_, 0, kSlackFloats * sizeof(float));
}

void Tensor::fill(float value) { std::fill(data_, data_ + size_, value); }

void Tensor::allocate(size_t capacity) {
  release();
  size_t bytes = (capacity + kSlackFloats) * sizeof(float);
  bytes = (bytes + kAlignment - 1) / kAlignment * kAlignment;
  data_ = static_cast<float*>(std::aligned_alloc(kAlignment, bytes));
  if (!data_) throw std::bad_alloc();
  std::memset(data_, 0, bytes);
  capacity_ = capacity;
}

void Tensor::release() {
  std::free(data_);
  data_ = nullptr;
  capacity_ = 0;
}

}  // namespace dome
