// Benchmark of the least-squares machinery the fit runs on: Gauss-Newton assembly
// (1 and 2 threads) and the whole Ipopt solve, on synthetic problems shaped like a
// calibration: 29 global parameters, 6 residuals per pose, and with errors in
// variables 6 local joint corrections per pose (with a prior). The residual model is
// cheap and fixed, so the figures are the solver side's own cost.
//   bench_least_squares               the standard sizes
//   bench_least_squares POSES LOCALS  one size (e.g. 100000 6)
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "fit/ipopt_adapter.hpp"
#include "fit/least_squares.hpp"
#include "util/format.hpp"

namespace {

using rcal::Clock;
using rcal::since;

// Well-conditioned pseudo-random Jacobian entries in [-1, 1), from a hash of the
// position (no storage per pose), with a mild nonlinearity in the residual.
class Synthetic : public rcal::LeastSquaresProblem {
public:
    Synthetic(const int globals, const int poses, const int locals) : spec_(globals), n_(globals), l_(locals)
    {
        std::vector<int> all(static_cast<size_t>(globals));
        for (int j = 0; j < globals; ++j) {
            all[static_cast<size_t>(j)] = j;
        }
        for (int b = 0; b < poses; ++b) {
            const int first = spec_.add_block(kRows, all, locals);
            for (int i = 0; i < locals; ++i) {
                spec_.set_prior(first + i, 0.0, 0.1);
            }
        }
    }
    const rcal::LeastSquaresSpec& spec() const override { return spec_; }
    bool evaluate_block(const size_t b, const double* x, double* r, double* J) const override
    {
        const int w = n_ + l_;
        const double* l = x + spec_.local_begin[b];
        for (int i = 0; i < kRows; ++i) {
            double s = 0.01 * (coef(b, i, 63) + 0.5);
            for (int j = 0; j < w; ++j) {
                const double c = coef(b, i, j) + (j < n_ && i == j % kRows ? 3.0 : 0.0);
                s += c * (j < n_ ? x[j] - 0.001 * j : l[j - n_]);
                if (J != nullptr) {
                    J[i * w + j] = c;
                }
            }
            r[i] = s + 0.05 * s * s;
            if (J != nullptr) {
                for (int j = 0; j < w; ++j) {
                    J[i * w + j] *= 1.0 + 0.1 * s;
                }
            }
        }
        return true;
    }

private:
    static constexpr int kRows = 6;
    static double coef(const size_t b, const int i, const int j)
    {
        std::uint64_t z = b * 0x9e3779b97f4a7c15ULL + static_cast<std::uint64_t>(static_cast<unsigned>(i * 64 + j)) * 0xbf58476d1ce4e5b9ULL;
        z = (z ^ (z >> 31)) * 0x94d049bb133111ebULL;
        z ^= z >> 29;
        return static_cast<double>(z >> 11) * 0x1.0p-52 - 1.0;
    }
    rcal::LeastSquaresSpec spec_;
    int n_;
    int l_;
};

void run(const int poses, const int locals)
{
    const Clock::time_point t0 = Clock::now();
    const Synthetic p(29, poses, locals);
    const double t_spec = since(t0);
    double t_lin[2] = {0, 0};
    double t_cost = 0;
    size_t nnz = 0;
    for (int threads = 1; threads <= 2; ++threads) {
        const rcal::GaussNewton gn(p, threads);
        nnz = gn.hessian_nonzeros();
        std::vector<double> g(static_cast<size_t>(p.spec().variable_count));
        std::vector<double> h(nnz);
        double cost = 0;
        const int reps = poses < 1000 ? 200 : 5;
        Clock::time_point t = Clock::now();
        for (int k = 0; k < reps; ++k) {
            gn.linearize(p.spec().start.data(), &cost, g.data(), h.data());
        }
        t_lin[threads - 1] = since(t) / reps;
        t = Clock::now();
        for (int k = 0; k < reps; ++k) {
            gn.cost(p.spec().start.data(), &cost);
        }
        t_cost = since(t) / reps;
    }
    rcal::IpoptOptions o;
    o.threads = 2;
    const rcal::SolveReport r = rcal::solve_with_ipopt(p, o);
    std::printf("least squares %6d poses x 29 globals + %d locals: %8d variables, J^T J %9zu nnz\n", poses, locals,
                p.spec().variable_count, nnz);
    std::printf("  problem %.4f s; per linearize %.4f s (1 thread) %.4f s (2 threads); per cost %.4f s\n", t_spec,
                t_lin[0], t_lin[1], t_cost);
    std::printf("  ipopt: %s, %d iterations, %d evaluations; %.4f s = %.4f s evaluating + %.4f s Ipopt/MUMPS\n",
                rcal::termination_name(r.termination), r.iterations, r.evaluations, r.seconds, r.evaluation_seconds,
                r.seconds - r.evaluation_seconds);
}

}  // namespace

int main(int argc, char** argv)
{
    if (argc == 3) {
        run(std::atoi(argv[1]), std::atoi(argv[2]));
        return 0;
    }
    run(81, 0);
    run(10000, 0);
    run(81, 5);
    run(10000, 5);
    return 0;
}
