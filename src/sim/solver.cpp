#include "unfurl/sim/solver.hpp"

namespace unfurl::sim {

std::string to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::optimal:
      return "optimal";
    case SolveStatus::infeasible:
      return "infeasible";
    case SolveStatus::iteration_limit:
      return "iteration_limit";
    case SolveStatus::numerical_failure:
      return "numerical_failure";
    case SolveStatus::invalid_input:
      return "invalid_input";
  }
  return "unknown";
}

}  // namespace unfurl::sim
