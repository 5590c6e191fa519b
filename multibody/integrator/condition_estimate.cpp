#include "mechsynth/multibody/integrator/condition_estimate.hpp"

#include <type_traits>

#include <klu.h>

namespace mechsynth::multibody {

static_assert(std::is_same_v<SuiteSparse_long, std::int64_t> || sizeof(SuiteSparse_long) == sizeof(std::int64_t));

double reciprocalCondition(std::int64_t n, const std::int64_t* colptr, const std::int64_t* rowval, const double* values) {
  if (n == 0) return 1.0;
  auto* ap = const_cast<SuiteSparse_long*>(reinterpret_cast<const SuiteSparse_long*>(colptr));
  auto* ai = const_cast<SuiteSparse_long*>(reinterpret_cast<const SuiteSparse_long*>(rowval));
  auto* ax = const_cast<double*>(values);
  klu_l_common common;
  klu_l_defaults(&common);
  common.halt_if_singular = 1;
  klu_l_symbolic* symbolic = klu_l_analyze(n, ap, ai, &common);
  if (!symbolic) return 0.0;
  klu_l_numeric* numeric = klu_l_factor(ap, ai, ax, symbolic, &common);
  double r = 0.0;
  if (numeric && common.status == KLU_OK && klu_l_condest(ap, ax, symbolic, numeric, &common) && common.condest > 0.0)
    r = 1.0 / common.condest;
  if (numeric) klu_l_free_numeric(&numeric, &common);
  klu_l_free_symbolic(&symbolic, &common);
  return r;
}

}  // namespace mechsynth::multibody
