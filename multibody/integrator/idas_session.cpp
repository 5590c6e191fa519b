#include "mechsynth/multibody/integrator/idas_session.hpp"

#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nonlinearsolver.h>

namespace mechsynth::multibody {

IdasSession::~IdasSession() {
  if (ida) IDAFree(&ida);
  if (NLSsens) SUNNonlinSolFree(NLSsens);
  if (NLS) SUNNonlinSolFree(NLS);
  if (LS_damped) SUNLinSolFree(LS_damped);
  if (A_damped) SUNMatDestroy(A_damped);
  if (LS) SUNLinSolFree(LS);
  if (A) SUNMatDestroy(A);
  if (yS) N_VDestroyVectorArray(yS, ns);
  if (ypS) N_VDestroyVectorArray(ypS, ns);
  if (atolS) N_VDestroyVectorArray(atolS, ns);
  for (N_Vector v : {y, yp, ytmp, id, atol})
    if (v) N_VDestroy(v);
  if (ctx) SUNContext_Free(&ctx);
}

}  // namespace mechsynth::multibody
