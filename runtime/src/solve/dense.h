// Eigen dense matrices and vectors whose storage comes from the installed
// shellik::Allocator (allocator.h). Eigen's own dynamic matrices allocate
// with malloc, which no hook reaches; these are Eigen::Maps over a
// shellik::Vector, so every Eigen expression works on them unchanged while
// sizing (resize, setZero(n), assignment from an expression of another size)
// goes through the allocator. Pass them on as Eigen::Ref or as Dense: a
// parameter of type const Eigen::VectorXd& would copy one into a malloc'd
// temporary, which the allocation tests catch.
#pragma once

#include <utility>

#include <Eigen/Core>

#include "shellik/allocator.h"

namespace shellik::detail {

template <class Plain>
class Dense : public Eigen::Map<Plain> {
  using Base = Eigen::Map<Plain>;
  static constexpr bool kIsVector = Plain::ColsAtCompileTime == 1;

 public:
  using Index = Eigen::Index;

  Dense() : Base(nullptr, 0, kIsVector ? 1 : 0) {}
  Dense(const Dense& other) : Base(nullptr, 0, kIsVector ? 1 : 0), storage_(other.storage_) {
    rebind(other.rows(), other.cols());
  }
  Dense(Dense&& other) noexcept : Base(nullptr, 0, kIsVector ? 1 : 0), storage_(std::move(other.storage_)) {
    rebind(other.rows(), other.cols());
    other.rebind(0, kIsVector ? 1 : 0);
  }
  Dense& operator=(const Dense& other) {
    if (this != &other) {
      storage_ = other.storage_;
      rebind(other.rows(), other.cols());
    }
    return *this;
  }
  Dense& operator=(Dense&& other) noexcept {
    if (this != &other) {
      storage_ = std::move(other.storage_);
      rebind(other.rows(), other.cols());
      other.rebind(0, kIsVector ? 1 : 0);
    }
    return *this;
  }
  // From any expression: takes its size first. (The expression must not read
  // this object when the size changes; none in the runtime does.)
  template <class Expression>
  Dense& operator=(const Eigen::DenseBase<Expression>& expression) {
    resize(expression.rows(), expression.cols());
    Base::operator=(expression);
    return *this;
  }

  void resize(Index rows, Index cols) {
    storage_.resize(static_cast<std::size_t>(rows * cols));
    rebind(rows, cols);
  }
  void resize(Index size) requires kIsVector { resize(size, 1); }
  using Base::setZero;
  void setZero(Index size) requires kIsVector {
    resize(size);
    Base::setZero();
  }
  void setZero(Index rows, Index cols) {
    resize(rows, cols);
    Base::setZero();
  }
  void setIdentity(Index rows, Index cols) {
    resize(rows, cols);
    Base::setIdentity();
  }

  // Bytes held (memory reports).
  std::size_t capacity_bytes() const { return storage_.capacity() * sizeof(typename Plain::Scalar); }

 private:
  void rebind(Index rows, Index cols) { new (static_cast<Base*>(this)) Base(storage_.data(), rows, cols); }

  Vector<typename Plain::Scalar> storage_;
};

using DenseVector = Dense<Eigen::VectorXd>;
using DenseMatrix = Dense<Eigen::MatrixXd>;
using DenseRowMatrix = Dense<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;

}  // namespace shellik::detail
