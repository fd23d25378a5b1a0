// StaticVector<T, N>: a vector with its capacity in the type and its storage as a member.
//
// Contract
// - Never allocates. push_back/emplace_back return false (and change nothing) when full; the caller
//   decides what a full vector means. Capacity N is a compile-time constant (N > 0).
// - Elements are constructed on insertion and destroyed on removal, as in std::vector; unlike
//   std::vector, moving a StaticVector moves its elements one by one (O(size)).
// - Indexing is unchecked in release builds (asserted in debug builds).
//
// Model: ETL etl::vector<T, N>, boost::container::static_vector.
#pragma once

#include <cassert>
#include <cstddef>
#include <new>
#include <type_traits>
#include <utility>

namespace lcv {

template <typename T, std::size_t N>
class StaticVector {
  static_assert(N > 0, "StaticVector needs a capacity of at least 1");

 public:
  using value_type = T;
  using iterator = T*;
  using const_iterator = const T*;

  StaticVector() noexcept = default;
  StaticVector(const StaticVector& other) noexcept(std::is_nothrow_copy_constructible_v<T>) {
    for (const T& element : other) {
      new (slot(size_++)) T(element);
    }
  }
  StaticVector(StaticVector&& other) noexcept(std::is_nothrow_move_constructible_v<T>) {
    for (T& element : other) {
      new (slot(size_++)) T(std::move(element));
    }
    other.clear();
  }
  StaticVector& operator=(const StaticVector& other) noexcept(
      std::is_nothrow_copy_constructible_v<T>) {
    if (this != &other) {
      clear();
      for (const T& element : other) {
        new (slot(size_++)) T(element);
      }
    }
    return *this;
  }
  StaticVector& operator=(StaticVector&& other) noexcept(std::is_nothrow_move_constructible_v<T>) {
    if (this != &other) {
      clear();
      for (T& element : other) {
        new (slot(size_++)) T(std::move(element));
      }
      other.clear();
    }
    return *this;
  }
  ~StaticVector() { clear(); }

  /// Appends a copy of `value`. Returns false, changing nothing, when full.
  [[nodiscard]] bool push_back(const T& value) noexcept(std::is_nothrow_copy_constructible_v<T>) {
    return emplace_back(value);
  }
  [[nodiscard]] bool push_back(T&& value) noexcept(std::is_nothrow_move_constructible_v<T>) {
    return emplace_back(std::move(value));
  }
  /// Constructs an element at the end. Returns false, changing nothing, when full.
  template <typename... Args>
  [[nodiscard]] bool emplace_back(Args&&... args) noexcept(
      std::is_nothrow_constructible_v<T, Args...>) {
    if (size_ == N) {
      return false;
    }
    new (slot(size_)) T(std::forward<Args>(args)...);
    ++size_;
    return true;
  }

  /// Removes the last element. Precondition: !empty().
  void pop_back() noexcept {
    assert(size_ > 0);
    --size_;
    data()[size_].~T();
  }
  /// Removes element `index` by moving the last element into its place (O(1), order not kept).
  void erase_unordered(std::size_t index) noexcept(std::is_nothrow_move_assignable_v<T>) {
    assert(index < size_);
    if (index + 1 != size_) {
      data()[index] = std::move(data()[size_ - 1]);
    }
    pop_back();
  }
  void clear() noexcept {
    while (size_ > 0) {
      pop_back();
    }
  }

  [[nodiscard]] T& operator[](std::size_t index) noexcept {
    assert(index < size_);
    return data()[index];
  }
  [[nodiscard]] const T& operator[](std::size_t index) const noexcept {
    assert(index < size_);
    return data()[index];
  }
  [[nodiscard]] T& front() noexcept { return (*this)[0]; }
  [[nodiscard]] const T& front() const noexcept { return (*this)[0]; }
  [[nodiscard]] T& back() noexcept { return (*this)[size_ - 1]; }
  [[nodiscard]] const T& back() const noexcept { return (*this)[size_ - 1]; }

  [[nodiscard]] T* data() noexcept { return std::launder(reinterpret_cast<T*>(storage_)); }
  [[nodiscard]] const T* data() const noexcept {
    return std::launder(reinterpret_cast<const T*>(storage_));
  }
  [[nodiscard]] iterator begin() noexcept { return data(); }
  [[nodiscard]] iterator end() noexcept { return data() + size_; }
  [[nodiscard]] const_iterator begin() const noexcept { return data(); }
  [[nodiscard]] const_iterator end() const noexcept { return data() + size_; }

  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] static constexpr std::size_t capacity() noexcept { return N; }
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  [[nodiscard]] bool full() const noexcept { return size_ == N; }

 private:
  void* slot(std::size_t index) noexcept { return storage_ + index * sizeof(T); }

  alignas(T) unsigned char storage_[N * sizeof(T)];
  std::size_t size_ = 0;
};

}  // namespace lcv
