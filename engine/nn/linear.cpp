#include "engine/nn/linear.hpp"

#include "engine/nn/eigen_views.hpp"

namespace bc::nn {

template <typename S>
void Linear<S>::Forward(const S* params, const S* x, int n, S* y) const {
  ConstRowMatMap<S> w(params, shape.out, shape.in);
  ConstVecMap<S> b(params + shape.WeightCount(), shape.out);
  MatMap<S> ym(y, shape.out, n);
  ym.noalias() = w * ConstMatMap<S>(x, shape.in, n);
  ym.colwise() += b;
}

template <typename S>
void Linear<S>::Backward(const S* params, const S* x, const S* dy, int n, S* dparams, S* dx) const {
  ConstMatMap<S> dym(dy, shape.out, n);
  RowMatMap<S>(dparams, shape.out, shape.in).noalias() +=
      dym * ConstMatMap<S>(x, shape.in, n).transpose();
  VecMap<S>(dparams + shape.WeightCount(), shape.out) += dym.rowwise().sum();
  if (dx != nullptr) {
    MatMap<S>(dx, shape.in, n).noalias() =
        ConstRowMatMap<S>(params, shape.out, shape.in).transpose() * dym;
  }
}

template struct Linear<float>;
template struct Linear<double>;

}  // namespace bc::nn
