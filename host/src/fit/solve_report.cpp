#include "fit/solve_report.hpp"

#include "util/enum_names.hpp"

namespace rcal {

namespace {

const EnumName<Termination> kTerminations[] = {
    {Termination::NotRun, "not-run"},
    {Termination::Converged, "converged"},
    {Termination::Acceptable, "acceptable"},
    {Termination::MaxIterations, "max-iterations"},
    {Termination::MaxTime, "max-time"},
    {Termination::UserStop, "user-stop"},
    {Termination::EvaluationError, "evaluation-error"},
    {Termination::Failure, "failure"},
};

}  // namespace

const char* termination_name(const Termination t) { return enum_name(kTerminations, t, "failure"); }

}  // namespace rcal
