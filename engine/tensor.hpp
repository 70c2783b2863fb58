// Tensor: a dense float32 array of up to four dimensions (NCHW for images),
// 64-byte aligned, with zeroed slack after the last element so that SIMD
// kernels may read (never write) a little past the end.
#pragma once

#include <cstddef>
#include <initializer_list>
#include <string>
#include <vector>

namespace dome {

using Shape = std::vector<int>;

std::string shape_to_string(const Shape& shape);
size_t shape_elements(const Shape& shape);

class Tensor {
 public:
  static constexpr size_t kAlignment = 64;
  // Floats after the last element that are allocated, zeroed and readable.
  static constexpr size_t kSlackFloats = 64;

  Tensor() = default;
  explicit Tensor(Shape shape);
  Tensor(std::initializer_list<int> shape) : Tensor(Shape(shape)) {}
  ~Tensor();
  Tensor(const Tensor& other);
  Tensor& operator=(const Tensor& other);
  Tensor(Tensor&& other) noexcept;
  Tensor& operator=(Tensor&& other) noexcept;

  // Changes the shape; reallocates only if the new size exceeds the capacity.
  // Contents are unspecified afterwards (slack stays zero).
  void resize(const Shape& shape);
  // The same without building a temporary Shape (no heap allocation when the
  // capacity suffices and the rank is unchanged).
  void resize(std::initializer_list<int> dims);

  const Shape& shape() const { return shape_; }
  int dim(int i) const { return shape_[static_cast<size_t>(i)]; }
  int rank() const { return static_cast<int>(shape_.size()); }
  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }

  float* data() { return data_; }
  const float* data() const { return data_; }
  float& operator[](size_t i) { return data_[i]; }
  float operator[](size_t i) const { return data_[i]; }

  // Pointer to item n of the first dimension (an image of an NCHW batch).
  float* item(int n) { return data_ + static_cast<size_t>(n) * item_size(); }
  const float* item(int n) const { return data_ + static_cast<size_t>(n) * item_size(); }
  size_t item_size() const { return shape_.empty() ? 0 : size_ / static_cast<size_t>(shape_[0]); }

  void fill(float value);

 private:
  void allocate(size_t capacity);
  void release();

  Shape shape_;
  size_t size_ = 0;
  size_t capacity_ = 0;
  float* data_ = nullptr;
};

}  // namespace dome
