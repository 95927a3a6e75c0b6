#include "error_model.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <set>
#include <string>

#include "error_model_candidates.hpp"
#include "errors.hpp"
#include "geometry.hpp"

namespace rcal {

Approach parse_approach(const std::string& text)
{
    if (text == "edh") {
        return Approach::EDH;
    }
    if (text == "inc") {
        return Approach::Inc;
    }
    if (text == "modinc") {
        return Approach::ModInc;
    }
    throw UsageError("unknown approach '" + text + "' (edh, inc or modinc)");
}

const char* approach_name(const Approach a)
{
    switch (a) {
    case Approach::EDH:
        return "edh";
    case Approach::Inc:
        return "inc";
    case Approach::ModInc:
        return "modinc";
    }
    return "?";
}

const char* kind_name(const ParamKind k) { return k == ParamKind::Rotation ? "rotation" : "translation"; }

void Candidates::add(Factor f, const std::string& name, const std::string& frame, const int joint_offset)
{
    if (!name.empty()) {
        f.param = static_cast<int>(params.size());
        Parameter p;
        p.name = name;
        p.kind = f.kind == Factor::Kind::Rot ? ParamKind::Rotation : ParamKind::Translation;
        p.frame = frame;
        p.nominal = f.value;
        p.factor = static_cast<int>(chain.factors.size());
        p.joint_offset = joint_offset;
        params.push_back(p);
    }
    chain.factors.push_back(f);
}

Candidates incremental_candidates(const Robot& robot, const bool offsets)
{
    const Chain nom = nominal_chain(robot);
    const int n = nom.joint_count();
    Candidates c;
    c.chain.joint_types = nom.joint_types;
    for (const Factor& f : nom.factors) {
        if (f.kind != Factor::Kind::Joint) {
            c.add(f);
            continue;
        }
        // B_j (Eq. 22): the error of joint j+1's axis, in its frame right before its
        // motion, where z is the axis.
        const int j = f.joint;
        const std::string i = std::to_string(j);
        const std::string frame = j == 0 ? "base" : "link " + i;
        c.add(Factor::rot(Axis::X, 0.0), "dalpha" + i, frame);
        c.add(Factor::rot(Axis::Y, 0.0), "dbeta" + i, frame);
        if (nom.joint_types[static_cast<size_t>(j)] == JointType::Revolute) {
            c.add(Factor::trans(Axis::X, 0.0), "da" + i, frame);
            c.add(Factor::trans(Axis::Y, 0.0), "db" + i, frame);
        }
        c.add(f);
        if (offsets) {
            // D_{j+1} (Eq. 25) next to the motion it offsets.
            const std::string q = std::to_string(j + 1);
            const Factor d = nom.joint_types[static_cast<size_t>(j)] == JointType::Revolute
                                 ? Factor::rot(Axis::Z, 0.0)
                                 : Factor::trans(Axis::Z, 0.0);
            c.add(d, "dq" + q, "joint " + q, j);
        }
    }
    // C (Eq. 22) at the tool.
    const std::string i = std::to_string(n);
    c.add(Factor::rot(Axis::X, 0.0), "dalpha" + i, "gripper");
    c.add(Factor::rot(Axis::Y, 0.0), "dbeta" + i, "gripper");
    c.add(Factor::rot(Axis::Z, 0.0), "dgamma" + i, "gripper");
    c.add(Factor::trans(Axis::X, 0.0), "da" + i, "gripper");
    c.add(Factor::trans(Axis::Y, 0.0), "db" + i, "gripper");
    c.add(Factor::trans(Axis::Z, 0.0), "dc" + i, "gripper");
    // ModInc keeps the joint offsets explicit: they go first.
    for (int k = 0; k < static_cast<int>(c.params.size()); ++k) {
        if (c.params[static_cast<size_t>(k)].joint_offset >= 0) {
            c.order.push_back(k);
        }
    }
    for (int k = 0; k < static_cast<int>(c.params.size()); ++k) {
        if (c.params[static_cast<size_t>(k)].joint_offset < 0) {
            c.order.push_back(k);
        }
    }
    return c;
}

namespace {

Candidates candidates(const Robot& robot, const Approach a)
{
    return a == Approach::EDH ? edh_candidates(robot) : incremental_candidates(robot, a == Approach::ModInc);
}

ColumnElimination run(const Candidates& c, const Robot& robot, const int G, const bool relations = true)
{
    const ParamFrames f = param_frames(c.chain, static_cast<int>(c.params.size()), G, Eigen::VectorXd());
    return eliminate_columns(f, c.order, sample_configurations(robot, kAnalysisConfigurations, kAnalysisSeed),
                             length_scale(robot), relations);
}

std::set<std::string> kept_names(const Candidates& c, const ColumnElimination& e)
{
    std::set<std::string> s;
    for (size_t k = 0; k < c.params.size(); ++k) {
        if (!e.dead[k]) {
            s.insert(c.params[k].name);
        }
    }
    return s;
}

// The same robot with its geometry moved off any special position, in stages that
// disturb the approach's structural redundancies as little as possible: the tool
// point (level 1), also the tool's orientation (2), also the base and every joint row
// (3). Small enough that no parallel axis stops counting as parallel.
Robot perturbed(const Robot& robot, const int level)
{
    Robot r = robot;
    Rng rng(std::uint64_t{0xdef1c1e47} + static_cast<std::uint64_t>(level));
    const double L = length_scale(robot);
    const auto small = [&rng](double size) { return (2.0 * rng.uniform() - 1.0) * size; };
    const auto shift = [&](Eigen::Isometry3d& T) {
        T.translation() += T.linear() * Eigen::Vector3d(small(0.02 * L), small(0.02 * L), small(0.02 * L));
    };
    const auto turn = [&](Eigen::Isometry3d& T) {
        T.linear() = T.linear() * rotation_exp(Eigen::Vector3d(small(0.02), small(0.02), small(0.02)));
    };
    shift(r.flange_T_tool);
    if (level >= 2) {
        turn(r.flange_T_tool);
    }
    if (level >= 3) {
        shift(r.world_T_base);
        turn(r.world_T_base);
        for (JointDesc& j : r.joints) {
            j.theta += small(0.01);
            j.alpha += small(0.01);
            j.d += small(0.01 * L);
            j.a += small(0.01 * L);
        }
    }
    return r;
}

// Names the parameters this geometry loses (Sec. 9 says what is redundant; this says
// what is redundant only here): those the same approach keeps for the robot moved off
// its special geometry but not for the robot as described.
std::vector<std::string> deficient_names(const Robot& robot, const Approach a, const Candidates& c,
                                         const ColumnElimination& e, const int N)
{
    const std::set<std::string> here = kept_names(c, e);
    std::vector<std::string> out;
    for (int level = 1; level <= 3 && out.empty(); ++level) {
        const Robot moved = perturbed(robot, level);
        const Candidates cm = candidates(moved, a);
        const ColumnElimination em = run(cm, moved, robot.G());
        if (em.rank < N) {
            continue;
        }
        for (size_t k = 0; k < cm.params.size(); ++k) {
            if (!em.dead[k] && here.count(cm.params[k].name) == 0) {
                out.push_back(cm.params[k].name);
            }
        }
    }
    if (out.empty()) {
        // No generic reference: name the last candidates the elimination dropped.
        const int lost = N - e.rank;
        for (auto it = c.order.rbegin(); it != c.order.rend() && static_cast<int>(out.size()) < lost; ++it) {
            if (e.dead[static_cast<size_t>(*it)]) {
                out.insert(out.begin(), c.params[static_cast<size_t>(*it)].name);
            }
        }
    }
    return out;
}

// External parameters (Eq. 13): those in the span of a rigid motion of the base
// (6 world twists) and of the tool (6 tool-frame twists, of which G are measured),
// which are put first in the elimination order.
void mark_external(ErrorModel& m, const Robot& robot)
{
    const int n = static_cast<int>(m.params.size());
    Chain aug;
    aug.joint_types = m.chain.joint_types;
    // Six twists about the frame where they stand: T(x) T(y) T(z) R(x) R(y) R(z) at 0.
    const auto twists = [&aug](const int first) {
        const Axis axes[3] = {Axis::X, Axis::Y, Axis::Z};
        for (int k = 0; k < 6; ++k) {
            aug.factors.push_back(k < 3 ? Factor::trans(axes[k], 0.0, first + k)
                                        : Factor::rot(axes[k - 3], 0.0, first + k));
        }
    };
    twists(n);
    aug.factors.insert(aug.factors.end(), m.chain.factors.begin(), m.chain.factors.end());
    twists(n + 6);
    std::vector<int> order;
    for (int k = 0; k < 12; ++k) {
        order.push_back(n + k);
    }
    for (int k = 0; k < n; ++k) {
        order.push_back(k);
    }
    const ParamFrames f = param_frames(aug, n + 12, m.G, Eigen::VectorXd());
    const ColumnElimination e = eliminate_columns(
        f, order, sample_configurations(robot, kAnalysisConfigurations, kAnalysisSeed), length_scale(robot));
    m.N_internal = 0;
    for (int k = 0; k < n; ++k) {
        m.params[static_cast<size_t>(k)].external = e.dead[static_cast<size_t>(k)];
        m.N_internal += e.dead[static_cast<size_t>(k)] ? 0 : 1;
    }
}

}  // namespace

ErrorModel build_error_model(const Robot& robot, const Approach approach, const ModelDetail detail)
{
    const bool full = detail == ModelDetail::Full;
    ErrorModel m;
    m.approach = approach;
    m.R = robot.revolute_count();
    m.P = robot.prismatic_count();
    m.G = robot.G();
    m.N = 4 * m.R + 2 * m.P + m.G;

    const Candidates c = candidates(robot, approach);
    const ColumnElimination e = run(c, robot, m.G, full);
    if (e.rank > m.N) {
        throw ComputeError(std::string(approach_name(approach)) + ": internal: " + std::to_string(e.rank) +
                           " independent parameters found for " + robot.name + ", more than N = " +
                           std::to_string(m.N));
    }
    // What the full pose would show tells redundancy from partial measurement.
    const ColumnElimination e6 = m.G < 6 && full ? run(c, robot, 6) : e;
    if (e.rank < m.N) {
        m.deficient = deficient_names(robot, approach, c, e, m.N);
    }
    const std::set<std::string> lost(m.deficient.begin(), m.deficient.end());

    m.chain = c.chain;
    std::vector<int> index(c.params.size(), -1);
    for (size_t k = 0; k < c.params.size(); ++k) {
        if (!e.dead[k]) {
            index[k] = static_cast<int>(m.params.size());
            m.params.push_back(c.params[k]);
        }
    }
    for (Factor& f : m.chain.factors) {
        if (f.param >= 0) {
            f.param = index[static_cast<size_t>(f.param)];
        }
    }
    for (size_t k = 0; k < c.params.size(); ++k) {
        if (!e.dead[k]) {
            continue;
        }
        Elimination x;
        x.name = c.params[k].name;
        x.kind = c.params[k].kind;
        for (const RelationTerm& t : e.relation[k]) {
            x.redundant_with.push_back(c.params[static_cast<size_t>(t.param)].name);
            x.coefficients.push_back(t.coefficient);
        }
        const bool no_effect = e.column_norm[k] == 0.0 || (full && e.relation[k].empty());
        if (lost.count(x.name) != 0) {
            x.reason = "not identifiable in this geometry";
        } else if (full && (!e6.dead[k] || (no_effect && e6.column_norm[k] > 0.0 && m.G < 6))) {
            x.reason = "not seen with G = " + std::to_string(m.G);
        } else if (no_effect) {
            x.reason = "no effect on the tool";
        } else {
            x.reason = "redundant";
        }
        m.eliminated.push_back(x);
    }
    m.identifiability.configurations = kAnalysisConfigurations;
    m.identifiability.rank = e.rank;
    m.identifiability.condition = e.sigma_min > 0 ? e.sigma_max / e.sigma_min : 0.0;
    if (full) {
        mark_external(m, robot);
    }
    return m;
}

ParamFrames model_frames(const ErrorModel& model, const Eigen::VectorXd& delta)
{
    return param_frames(model.chain, static_cast<int>(model.params.size()), model.G, delta);
}

void identification_rows(const ErrorModel& model, const ParamFrames& frames, const rcal_data_t& fk, double* out)
{
    // The frames carry G and N already; they must be this model's.
    assert(frames.G == model.G && frames.axes.size() == model.params.size());
    identification_rows(frames, fk, out);
}

}  // namespace rcal
