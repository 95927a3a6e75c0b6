// The CSV reader (issue 13's target: <= 0.5 us a pose): load_dataset on 10 000
// simulated poses of seed5 (G = 5, 11 numeric columns and an id), the file already
// in the page cache, best of 20; and the table alone (CsvTable::load, no numbers).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

#include "data/dataset.hpp"
#include "data/simulate.hpp"
#include "model/error_model.hpp"
#include "model/robot.hpp"
#include "util/csv.hpp"
#include "util/random.hpp"
#include "util/format.hpp"

namespace {

using rcal::Clock;
using rcal::since;

template <class F>
double best_seconds(const int n, F f)
{
    double best = 1e9;
    for (int i = 0; i < n; ++i) {
        const Clock::time_point t = Clock::now();
        f();
        best = std::min(best, since(t));
    }
    return best;
}

}  // namespace

int main()
{
    const rcal::Robot robot = rcal::load_robot("tests/data/robots/seed5.yaml");
    const rcal::ErrorModel m = rcal::build_error_model(robot, rcal::Approach::ModInc, rcal::ModelDetail::Parameters);
    rcal::Rng rng(rcal::error_seed(77));
    const rcal_model_t truth = m.chain.compile(rcal::random_errors(m, 1e-3, 1e-3, rng));
    rcal::SimulationOptions so;
    so.poses = 10000;
    so.seed = 77;
    so.noise_position = 0.05e-3;
    so.noise_angle = 1e-4;
    rcal::Dataset data = rcal::simulate_poses(robot, truth, so);
    data.has_id = true;
    for (size_t i = 0; i < data.poses.size(); ++i) {
        data.poses[i].id = std::to_string(i + 1);
    }
    char path[] = "/tmp/rcal-bench-dataset-XXXXXX";
    const int fd = mkstemp(path);
    if (fd < 0) {
        std::perror("mkstemp");
        return 1;
    }
    close(fd);
    rcal::save_dataset(path, data, robot);
    const double poses = static_cast<double>(data.poses.size());
    size_t rows = 0;
    const double table = best_seconds(20, [&] { rows = rcal::CsvTable::load(path).rows(); });
    const double whole = best_seconds(20, [&] { rows += rcal::load_dataset(path, robot).poses.size(); });
    std::printf("\n== the CSV reader: %d poses of seed5 (id, q1..q5, x y z, ux uy uz), best of 20 ==\n",
                static_cast<int>(poses));
    std::printf("  load_dataset (read, split, parse, check): %.3f us a pose (target <= 0.5 us), %.2f ms in all\n",
                1e6 * whole / poses, 1e3 * whole);
    std::printf("  CsvTable::load alone (read and split):    %.3f us a pose\n", 1e6 * table / poses);
    std::remove(path);
    return rows > 0 ? 0 : 1;
}
