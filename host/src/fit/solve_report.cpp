#include "fit/solve_report.hpp"

namespace rcal {

const char* termination_name(const Termination t)
{
    switch (t) {
    case Termination::NotRun:
        return "not-run";
    case Termination::Converged:
        return "converged";
    case Termination::Acceptable:
        return "acceptable";
    case Termination::MaxIterations:
        return "max-iterations";
    case Termination::MaxTime:
        return "max-time";
    case Termination::UserStop:
        return "user-stop";
    case Termination::EvaluationError:
        return "evaluation-error";
    case Termination::Failure:
        return "failure";
    }
    return "failure";
}

}  // namespace rcal
