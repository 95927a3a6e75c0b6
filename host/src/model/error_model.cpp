#include "model/error_model.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "model/error_model_candidates.hpp"
#include "model/geometry.hpp"
#include "util/enum_names.hpp"
#include "util/errors.hpp"

namespace rcal {

namespace {

const EnumName<Approach> kApproaches[] = {{Approach::EDH, "edh"}, {Approach::Inc, "inc"}, {Approach::ModInc, "modinc"}};
const EnumName<ParamKind> kKinds[] = {{ParamKind::Rotation, "rotation"}, {ParamKind::Translation, "translation"}};

}  // namespace

Approach parse_approach(const std::string& text)
{
    if (const auto a = enum_value(kApproaches, text)) {
        return *a;
    }
    throw UsageError("unknown approach '" + text + "' (" + enum_choices(kApproaches) + ")");
}

const char* approach_name(const Approach a) { return enum_name(kApproaches, a); }

const char* kind_name(const ParamKind k) { return enum_name(kKinds, k); }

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
            if (r.convention == Convention::URDF) {
                j.origin.translation() += Eigen::Vector3d(small(0.01 * L), small(0.01 * L), small(0.01 * L));
                j.origin.linear() = j.origin.linear() * rotation_exp(Eigen::Vector3d(small(0.01), small(0.01), 0.0));
                continue;
            }
            j.theta += small(0.01);
            j.alpha += small(0.01);
            j.d += small(0.01 * L);
            j.a += small(0.01 * L);
        }
    }
    return r;
}

// The complete set of this approach for the robot moved slightly off its special
// geometry (tool point, then tool orientation, then everything): its candidates and
// elimination (with relations), or false if no such move gives rank N.
bool generic_model(const Robot& robot, const Approach a, const int N, Candidates* cm, ColumnElimination* em)
{
    for (int level = 1; level <= 3; ++level) {
        const Robot moved = perturbed(robot, level);
        *cm = candidates(moved, a);
        *em = run(*cm, moved, robot.G(), true);
        if (em->rank >= N) {
            return true;
        }
    }
    return false;
}

// Where this geometry loses parameters (Sec. 9 says what is redundant; this says what
// is redundant only here): the elimination is rerun with the generic complete set
// first, in its usual order, then the other candidates, so the members of the
// complete set dropped are exactly those this geometry cannot tell from the ones kept
// before them, each with its relation to them (or without effect). When another
// candidate is kept (a parameter the complete set did not need but this geometry
// does), it takes the place of the dropped member that weighs most in its generic
// relation: that pair goes to *replaced, and *lost gets the others, N - rank names.
// c.order is rewritten to that order.
ColumnElimination deficient_elimination(const Robot& robot, const Approach a, Candidates& c, const int G, const int N,
                                        const bool relations, std::vector<std::string>* lost,
                                        std::vector<std::pair<std::string, std::string>>* replaced)
{
    Candidates cm;
    ColumnElimination em;
    const bool found = generic_model(robot, a, N, &cm, &em);
    const std::set<std::string> generic = found ? kept_names(cm, em) : std::set<std::string>();
    if (found) {
        std::vector<int> first;
        std::vector<int> rest;
        for (const int k : c.order) {
            (generic.count(c.params[static_cast<size_t>(k)].name) != 0 ? first : rest).push_back(k);
        }
        first.insert(first.end(), rest.begin(), rest.end());
        c.order = first;
    }
    const ColumnElimination e = run(c, robot, G, relations);
    lost->clear();
    replaced->clear();
    for (const int k : c.order) {
        const std::string& name = c.params[static_cast<size_t>(k)].name;
        if (e.dead[static_cast<size_t>(k)] && (!found || generic.count(name) != 0)) {
            lost->push_back(name);
        }
    }
    if (!found) {
        // No generic reference: the last N - rank candidates the elimination dropped.
        const size_t deficit = static_cast<size_t>(std::max(N - e.rank, 0));
        lost->erase(lost->begin(), lost->end() - static_cast<std::ptrdiff_t>(std::min(deficit, lost->size())));
        return e;
    }
    for (const int k : c.order) {
        const std::string& name = c.params[static_cast<size_t>(k)].name;
        if (e.dead[static_cast<size_t>(k)] || generic.count(name) != 0) {
            continue;
        }
        // A substitute: in the generic geometry its column is a combination of the
        // complete set's; the dropped member with the largest normalised share is the
        // one it stands in for.
        size_t s = 0;
        while (s < cm.params.size() && cm.params[s].name != name) {
            ++s;
        }
        double best = 0.0;
        auto best_it = lost->end();
        for (const RelationTerm& t : s < cm.params.size() ? em.relation[s] : std::vector<RelationTerm>()) {
            const std::string& member = cm.params[static_cast<size_t>(t.param)].name;
            const auto it = std::find(lost->begin(), lost->end(), member);
            const double w = std::abs(t.coefficient) * em.column_norm[static_cast<size_t>(t.param)];
            // A member without effect here is lost whatever else is kept.
            bool effect = false;
            for (size_t h = 0; h < c.params.size() && it != lost->end(); ++h) {
                effect = effect || (c.params[h].name == member && e.column_norm[h] > 0.0);
            }
            if (it != lost->end() && effect && w > best) {
                best = w;
                best_it = it;
            }
        }
        if (best_it != lost->end()) {
            replaced->emplace_back(*best_it, name);
            lost->erase(best_it);
        } else {
            replaced->emplace_back("", name);  // kept, standing in for no one in particular
        }
    }
    return e;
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

    Candidates c = candidates(robot, approach);
    ColumnElimination e = run(c, robot, m.G, full);
    if (e.rank > m.N) {
        throw ComputeError(std::string(approach_name(approach)) + ": internal: " + std::to_string(e.rank) +
                           " independent parameters found for " + robot.name + ", more than N = " +
                           std::to_string(m.N));
    }
    if (e.rank < m.N) {
        e = deficient_elimination(robot, approach, c, m.G, m.N, full, &m.deficient, &m.replaced);
    }
    // What the full pose would show tells redundancy from partial measurement.
    const ColumnElimination e6 = m.G < 6 && full ? run(c, robot, 6) : e;
    std::set<std::string> lost(m.deficient.begin(), m.deficient.end());
    std::map<std::string, std::string> replaced_by;
    for (const auto& r : m.replaced) {
        if (!r.first.empty()) {
            replaced_by[r.first] = r.second;
        }
    }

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
        } else if (replaced_by.count(x.name) != 0) {
            x.reason = "replaced by " + replaced_by[x.name] + " in this geometry";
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
