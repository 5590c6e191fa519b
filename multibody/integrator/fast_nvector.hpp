// A serial N_Vector whose arithmetic is compiled with the project's
// optimisation: Debian's SUNDIALS is built without it, and IDAS spends about
// half its time in vector operations on vectors of 10-40 entries. The vector
// is SUNDIALS' own serial vector (same content, so N_VGetArrayPointer and
// every other serial routine still work) with the hot operations, fused and
// vector-array ones included, replaced; clones inherit the replacements.
// Clones take their data one after another from an arena that the family
// shares, so that IDAS's vector arrays are blocks that the array operations
// sweep in one loop (sensitivities: one loop of ns n entries, not ns of n).
#pragma once

#include <nvector/nvector_serial.h>

namespace mechsynth::multibody {

N_Vector newFastSerialVector(sunindextype length, SUNContext ctx);

/// The data of a vector with the serial layout (this family's and SUNDIALS'
/// serial vectors), without N_VGetArrayPointer's two calls.
inline double* serialData(N_Vector v) { return NV_DATA_S(v); }

}  // namespace mechsynth::multibody
