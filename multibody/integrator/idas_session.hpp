// The SUNDIALS objects of one IDAS integration (context, IDAS memory, state
// and sensitivity vectors, matrix, linear and nonlinear solvers), owned
// together and freed together: also when the simulator's construction
// throws half-way through making them. Internal to multibody (it is one of
// the SUNDIALS adapters no public header includes).
#pragma once

#include <idas/idas.h>
#include <sundials/sundials_context.h>

namespace mechsynth::multibody {

struct IdasSession {
  SUNContext ctx = nullptr;
  void* ida = nullptr;
  N_Vector y = nullptr, yp = nullptr, ytmp = nullptr, id = nullptr, atol = nullptr;
  int ns = 0;  ///< sensitivity vectors in each array below
  N_Vector* yS = nullptr;
  N_Vector* ypS = nullptr;
  N_Vector* atolS = nullptr;  ///< (ns) absolute tolerances of the sensitivities
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  SUNMatrix A_damped = nullptr;          ///< KLU: the damped form's pattern (dynamic analysis)
  SUNLinearSolver LS_damped = nullptr;
  SUNNonlinearSolver NLS = nullptr, NLSsens = nullptr;  ///< kinematic analysis only

  IdasSession() = default;
  IdasSession(const IdasSession&) = delete;
  IdasSession& operator=(const IdasSession&) = delete;
  ~IdasSession();
};

}  // namespace mechsynth::multibody
