#pragma once
// SUNDIALS handles owned once and freed once (unique_ptr with the library's own destructors), and
// CVODE's return flags turned into pdilc::Error naming the call. Private to the sim layer's
// CVODE integrator (a detail/ header: not installed; nothing above the sim layer sees SUNDIALS).
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <type_traits>

#include "pdilc/base/error.hpp"

namespace pdilc::sundials {

struct ContextFree {
  void operator()(SUNContext c) const { SUNContext_Free(&c); }
};
struct VectorFree {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixFree {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct SolverFree {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
struct CvodeMemFree {
  void operator()(void* mem) const { CVodeFree(&mem); }
};
using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextFree>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorFree>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixFree>;
using SolverPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, SolverFree>;
using CvodeMemPtr = std::unique_ptr<void, CvodeMemFree>;

inline std::string flag_name(int flag) {
  char* s = CVodeGetReturnFlagName(flag);  // malloc'ed by CVODE
  std::string name = s ? s : "unknown flag";
  std::free(s);
  return name;
}

inline void check(int flag, const char* call) {
  if (flag < 0) fail("CVODE: ", call, " failed with ", flag_name(flag), " (", flag, ")");
}

template <class T>
inline T* check_ptr(T* p, const char* call) {
  if (!p) fail("CVODE: ", call, " failed (out of memory?)");
  return p;
}

}  // namespace pdilc::sundials
