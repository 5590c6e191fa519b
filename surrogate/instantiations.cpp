// The layer, network and optimiser templates compiled once, for float (the
// training) and double (the gradient checks). Their headers declare these
// instantiations extern: the files that use them compile none of it again,
// which halves the compile time of a file that builds a network.
#include "mechsynth/surrogate/activation.hpp"
#include "mechsynth/surrogate/adam.hpp"
#include "mechsynth/surrogate/dense.hpp"
#include "mechsynth/surrogate/gru.hpp"
#include "mechsynth/surrogate/max_pool1d.hpp"
#include "mechsynth/surrogate/separable_conv1d.hpp"
#include "mechsynth/surrogate/sequential.hpp"

namespace mechsynth::surrogate {

template class Activation<float>;
template class Activation<double>;
template class Dense<float>;
template class Dense<double>;
template class GRU<float>;
template class GRU<double>;
template class MaxPool1D<float>;
template class MaxPool1D<double>;
template class SeparableConv1D<float>;
template class SeparableConv1D<double>;
template class Sequential<float>;
template class Sequential<double>;
template class Adam<float>;
template class Adam<double>;

}  // namespace mechsynth::surrogate
