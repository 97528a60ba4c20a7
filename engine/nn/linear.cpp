#include "engine/nn/linear.hpp"

#include "engine/nn/eigen_views.hpp"
#include "engine/nn/gemm.hpp"

namespace bc::nn {

template <typename S>
void Linear<S>::Forward(const S* params, const S* x, int n, S* y) const {
  ConstVecMap<S> b(params + shape.WeightCount(), shape.out);
  MatMap<S> ym(y, shape.out, n);
  Gemm<S>(true, false, shape.out, n, shape.in, params, shape.in, x, shape.in, S(0), y, shape.out);
  ym.colwise() += b;
}

template <typename S>
void Linear<S>::Backward(const S* params, const S* x, const S* dy, int n, S* dparams, S* dx) const {
  ConstMatMap<S> dym(dy, shape.out, n);
  // dW += dy x^T, as its transpose x dy^T (dW is row-major).
  Gemm<S>(false, true, shape.in, shape.out, n, x, shape.in, dy, shape.out, S(1), dparams, shape.in);
  VecMap<S>(dparams + shape.WeightCount(), shape.out) += dym.rowwise().sum();
  if (dx != nullptr) {
    Gemm<S>(false, false, shape.in, n, shape.out, params, shape.in, dy, shape.out, S(0), dx,
            shape.in);
  }
}

template struct Linear<float>;
template struct Linear<double>;

}  // namespace bc::nn
