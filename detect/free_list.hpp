// A mutex-guarded free list of reusable objects (networks with their
// workspaces, scratch buffers): a const, thread-safe detector borrows one per
// call and gives it back, so repeated calls reuse memory that is already
// allocated and sized, and concurrent calls never share one.
#pragma once

#include <functional>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

namespace dome::detect {

template <typename T>
class FreeList {
 public:
  explicit FreeList(std::function<std::unique_ptr<T>()> make) : make_(std::move(make)) {}

  // Returns the object to the list when it goes out of scope.
  class Lease {
   public:
    Lease(FreeList& list, std::unique_ptr<T> obj) : list_(&list), obj_(std::move(obj)) {}
    Lease(Lease&& o) noexcept : list_(o.list_), obj_(std::move(o.obj_)) {}
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    Lease& operator=(Lease&&) = delete;
    ~Lease() {
      if (obj_) list_->release(std::move(obj_));
    }
    T& operator*() const { return *obj_; }
    T* operator->() const { return obj_.get(); }

   private:
    FreeList* list_;
    std::unique_ptr<T> obj_;
  };

  Lease acquire() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!free_.empty()) {
        auto obj = std::move(free_.back());
        free_.pop_back();
        return Lease(*this, std::move(obj));
      }
    }
    return Lease(*this, make_());
  }

 private:
  void release(std::unique_ptr<T> obj) {
    std::lock_guard<std::mutex> lock(mutex_);
    free_.push_back(std::move(obj));
  }

  std::function<std::unique_ptr<T>()> make_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<T>> free_;
};

}  // namespace dome::detect
