#pragma once
// Eigen views over raw buffers. Activations are column-major matrices with one
// column per (frame, pixel) or per window; weights are row-major [out, in], as
// PyTorch stores them, so a flat parameter vector maps onto them directly.
#include <Eigen/Core>
#include <vector>

namespace bc::nn {

template <typename S>
using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
template <typename S>
using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
template <typename S>
using MatMap = Eigen::Map<Mat<S>>;
template <typename S>
using ConstMatMap = Eigen::Map<const Mat<S>>;
template <typename S>
using RowMat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <typename S>
using RowMatMap = Eigen::Map<RowMat<S>>;
template <typename S>
using ConstRowMatMap = Eigen::Map<const RowMat<S>>;
template <typename S>
using VecMap = Eigen::Map<Vec<S>>;
template <typename S>
using ConstVecMap = Eigen::Map<const Vec<S>>;

/// Every buffer the maths reads or writes starts on a 64-byte boundary.
/// Eigen's vectorised reductions (dot products, sums) split a range into a
/// scalar head and aligned packets by the address of its first element, so
/// with malloc's 16-byte alignment the rounding of a training step depended on
/// where the heap happened to put each buffer, and two runs of the same seed
/// could drift apart. Aligned buffers make the results a function of the data.
template <typename T>
using AlignedVector = std::vector<T, Eigen::aligned_allocator<T>>;

}  // namespace bc::nn
