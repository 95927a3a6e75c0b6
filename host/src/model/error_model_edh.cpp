// The Extended D&H candidates (Sec. 5, Eq. 14-20): frames rebuilt on the joint axis
// lines of the nominal robot at q = 0, link by link, in the form each link needs.
#include <algorithm>
#include <cmath>
#include <string>

#include "model/error_model_candidates.hpp"
#include "model/geometry.hpp"
#include "model/identifiability.hpp"
#include "util/errors.hpp"

namespace rcal {

namespace {

struct Line {
    Eigen::Vector3d o;  ///< a point [m], world
    Eigen::Vector3d z;  ///< unit direction
};

struct Frame {
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d o = Eigen::Vector3d::Zero();
    Eigen::Vector3d x() const { return R.col(0); }
    Eigen::Vector3d z() const { return R.col(2); }
};

bool parallel(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return a.cross(b).norm() < kParallelTolerance; }

// Closest points of two non-parallel lines: a.o + s a.z and b.o + t b.z.
void closest_points(const Line& a, const Line& b, double* s, double* t)
{
    const Eigen::Vector3d w0 = a.o - b.o;
    const double c = a.z.dot(b.z);
    const double d = a.z.dot(w0);
    const double e = b.z.dot(w0);
    const double den = 1.0 - c * c;
    *s = (c * e - d) / den;
    *t = (e - c * d) / den;
}

// Signed angle from a to b about axis n (a, b perpendicular to n).
double angle_about(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& n)
{
    return std::atan2(a.cross(b).dot(n), a.dot(b));
}

// The two tilts phi, beta with R(x, phi) R(y, beta) e_z = z_local (Eq. 16-17, 33).
void tilts(const Eigen::Vector3d& z_local, double* phi, double* beta)
{
    *beta = std::asin(std::clamp(z_local.x(), -1.0, 1.0));
    *phi = std::atan2(-z_local.y(), z_local.z());
}

class EdhBuilder {
public:
    explicit EdhBuilder(const Robot& robot) : robot_(robot), n_(robot.joint_count()), L_(length_scale(robot))
    {
        const Chain nom = nominal_chain(robot);
        out_.chain.joint_types = nom.joint_types;
        const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(n_);
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        for (size_t k = 0; k < nom.factors.size(); ++k) {
            if (nom.factors[k].kind == Factor::Kind::Joint) {
                lines_.push_back({T.translation(), T.linear().col(2)});
                xref_.push_back(T.linear().col(0));
            }
            T = T * nom.factor_transform(k, q0, Eigen::VectorXd());
        }
        tool_ = T;
        pr_origin_.assign(static_cast<size_t>(n_), Eigen::Vector3d::Zero());
    }

    Candidates build()
    {
        place_prismatic_lines();
        Frame f = base();
        for (int i = 1; i < n_; ++i) {
            f = link(i, f);
        }
        gripper(f);
        order();
        return out_;
    }

private:
    const Line& line(int j) const { return lines_[static_cast<size_t>(j)]; }
    bool prismatic(int j) const { return robot_.joints[static_cast<size_t>(j)].type == JointType::Prismatic; }
    static std::string num(int i) { return std::to_string(i); }

    // A prismatic joint's axis line is free (only its direction matters): put it where
    // the nominal offsets stay small, through the next axis (last joint: the tool
    // point), working from the tip so the next line is final.
    void place_prismatic_lines()
    {
        for (int j = n_ - 1; j >= 0; --j) {
            if (!prismatic(j)) {
                continue;
            }
            Line& lj = lines_[static_cast<size_t>(j)];
            if (j == n_ - 1) {
                lj.o = tool_.translation();
                continue;
            }
            const Line& next = line(j + 1);
            if (parallel(lj.z, next.z)) {
                // PR link (Eq. 17): the next frame sits on the next axis where the link
                // after it wants its origin (the D&H foot point), else nearest lj.o.
                Eigen::Vector3d target = next.o + (lj.o - next.o).dot(next.z) * next.z;
                if (j + 2 < n_ && !parallel(next.z, line(j + 2).z)) {
                    double s = 0.0;
                    double t = 0.0;
                    closest_points(next, line(j + 2), &s, &t);
                    target = next.o + s * next.z;
                }
                pr_origin_[static_cast<size_t>(j)] = target;
                lj.o = target;
            } else {
                double s = 0.0;
                double t = 0.0;
                closest_points(lj, next, &s, &t);
                lj.o = next.o + t * next.z;
            }
        }
    }

    // D&H (Eq. 15) from frame f to line `to`: R(z,theta) T(z,h) T(x,l) R(x,phi).
    Frame dh(const Frame& f, const Line& to, const Eigen::Vector3d& xref, int index, const std::string& frame,
             int joint)
    {
        const Line from{f.o, f.z()};
        double s = 0.0;
        double t = 0.0;
        closest_points(from, to, &s, &t);
        const Eigen::Vector3d p1 = from.o + s * from.z;
        const Eigen::Vector3d p2 = to.o + t * to.z;
        const Eigen::Vector3d nrm = from.z.cross(to.z).normalized();
        // x along the common normal; of its two senses take the description's, so the
        // nominal values read like the user's table (l may then be negative). The base
        // has no such row: there x points from z_G to joint 1's axis (l0 >= 0).
        double sense = 1.0;
        const bool from_axis = index == 0 && (p2 - p1).norm() > 1e-12 * L_;
        if (from_axis) {
            sense = (p2 - p1).dot(nrm) > 0 ? 1.0 : -1.0;
        } else if (std::abs(xref.dot(nrm)) > 0.5) {
            sense = xref.dot(nrm) > 0 ? 1.0 : -1.0;
        } else if ((p2 - p1).norm() > 1e-12 * L_) {
            sense = (p2 - p1).dot(nrm) > 0 ? 1.0 : -1.0;
        }
        const Eigen::Vector3d x = sense * nrm;
        const double theta = angle_about(f.x(), x, from.z);
        const double l = (p2 - p1).dot(x);
        const double phi = angle_about(from.z, to.z, x);
        const std::string i = num(index);
        const bool r_joint = joint >= 0 && !prismatic(joint);
        const bool p_joint = joint >= 0 && prismatic(joint);
        out_.add(Factor::rot(Axis::Z, theta), "theta" + i, frame, r_joint ? joint : -1);
        if (r_joint) {
            out_.add(Factor::joint_motion(joint));
        }
        out_.add(Factor::trans(Axis::Z, s), "h" + i, frame, p_joint ? joint : -1);
        if (p_joint) {
            out_.add(Factor::joint_motion(joint));
        }
        out_.add(Factor::trans(Axis::X, l), "l" + i, frame);
        out_.add(Factor::rot(Axis::X, phi), "phi" + i, frame);
        Frame g;
        g.R.col(0) = x;
        g.R.col(2) = to.z;
        g.R.col(1) = to.z.cross(x);
        g.o = p2;
        return g;
    }

    // Hayati (Eq. 16) from frame f to a (nearly) parallel line: R(z,theta) T(x,l)
    // R(x,phi) R(y,beta); the new origin is where the line crosses f's x-y plane.
    Frame hayati(const Frame& f, const Line& to, const Eigen::Vector3d& xref, int index, const std::string& frame,
                 int joint)
    {
        const Eigen::Vector3d z = f.z();
        const double t = (f.o - to.o).dot(z) / to.z.dot(z);
        const Eigen::Vector3d o = to.o + t * to.z;
        const Eigen::Vector3d v = o - f.o;
        Eigen::Vector3d x;
        double l = 0.0;
        if (v.norm() > 1e-9 * L_) {
            const double sense = (index == 0 || xref.dot(v) >= 0) ? 1.0 : -1.0;
            x = sense * v.normalized();
            l = sense * v.norm();
        } else {
            // Coaxial: no offset direction; keep the description's x.
            x = xref - xref.dot(z) * z;
            x = x.norm() > 1e-6 ? x.normalized() : f.x();
        }
        const double theta = angle_about(f.x(), x, z);
        Eigen::Matrix3d Ri;
        Ri.col(0) = x;
        Ri.col(1) = z.cross(x);
        Ri.col(2) = z;
        double phi = 0.0;
        double beta = 0.0;
        tilts(Ri.transpose() * to.z, &phi, &beta);
        const std::string i = num(index);
        out_.add(Factor::rot(Axis::Z, theta), "theta" + i, frame, joint);
        if (joint >= 0) {
            out_.add(Factor::joint_motion(joint));
        }
        out_.add(Factor::trans(Axis::X, l), "l" + i, frame);
        out_.add(Factor::rot(Axis::X, phi), "phi" + i, frame);
        out_.add(Factor::rot(Axis::Y, beta), "beta" + i, frame);
        Frame g;
        g.R = Ri * rot(Axis::X, phi) * rot(Axis::Y, beta);
        g.o = o;
        return g;
    }

    // PR (Eq. 17) after prismatic joint `joint` whose line reaches the (nearly)
    // parallel next line at target: T(z,l) T(y,h) R(x,phi) R(y,beta).
    Frame pr(const Frame& f, const Line& to, const Eigen::Vector3d& target, int index, int joint)
    {
        const Eigen::Vector3d v = f.R.transpose() * (target - f.o);
        if (std::abs(v.x()) > 1e-9 * L_) {
            throw ComputeError("edh: internal: the prismatic line of joint " + num(joint + 1) +
                               " misses its PR frame origin");
        }
        double phi = 0.0;
        double beta = 0.0;
        tilts(f.R.transpose() * to.z, &phi, &beta);
        const std::string i = num(index);
        const std::string frame = "link " + i;
        out_.add(Factor::trans(Axis::Z, v.z()), "l" + i, frame, joint);
        out_.add(Factor::joint_motion(joint));
        out_.add(Factor::trans(Axis::Y, v.y()), "h" + i, frame);
        out_.add(Factor::rot(Axis::X, phi), "phi" + i, frame);
        out_.add(Factor::rot(Axis::Y, beta), "beta" + i, frame);
        Frame g;
        g.R = f.R * rot(Axis::X, phi) * rot(Axis::Y, beta);
        g.o = target;
        return g;
    }

    // A_0: the measurement frame G to frame 0 on joint 1's axis.
    Frame base()
    {
        const Frame g;
        const Line& l1 = line(0);
        const Line zg{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()};
        if (!parallel(zg.z, l1.z)) {
            return dh(g, l1, xref_[0], 0, "base", -1);
        }
        const Eigen::Vector3d d = l1.o - l1.o.dot(zg.z) * zg.z;  // offset of l1 from z_G (nearly parallel)
        if (d.norm() > kBaseApartFraction * L_) {
            return hayati(g, l1, xref_[0], 0, "base", -1);
        }
        // Eq. 33: T(x,X0) T(y,Y0) R(x,chi0) R(y,psi0), frame 0 where l1 crosses z_G = 0.
        const Eigen::Vector3d o = l1.o - (l1.o.z() / l1.z.z()) * l1.z;
        double chi = 0.0;
        double psi = 0.0;
        tilts(l1.z, &chi, &psi);
        out_.add(Factor::trans(Axis::X, o.x()), "X0", "base");
        out_.add(Factor::trans(Axis::Y, o.y()), "Y0", "base");
        out_.add(Factor::rot(Axis::X, chi), "chi0", "base");
        out_.add(Factor::rot(Axis::Y, psi), "psi0", "base");
        Frame f;
        f.R = rot(Axis::X, chi) * rot(Axis::Y, psi);
        f.o = Eigen::Vector3d(o.x(), o.y(), 0.0);
        return f;
    }

    // A_i, i = 1..n-1: from frame i-1 (on joint i's axis) to frame i (on joint i+1's),
    // carrying joint i's motion (Eq. 18, 20).
    Frame link(int i, const Frame& f)
    {
        const int joint = i - 1;
        const Line& to = line(i);
        const std::string frame = "link " + num(i);
        if (!parallel(line(joint).z, to.z)) {
            return dh(f, to, xref_[static_cast<size_t>(i)], i, frame, joint);
        }
        if (!prismatic(joint)) {
            return hayati(f, to, xref_[static_cast<size_t>(i)], i, frame, joint);
        }
        return pr(f, to, pr_origin_[static_cast<size_t>(joint)], i, joint);
    }

    // A_n (Eq. 19): R6 after a revolute last joint, P6 after a prismatic one. Eq. 19's
    // rotations R(z,gamma) R(y,beta) R(x,alpha) lock when beta nears +-90 deg (a tool
    // mounted square to the flange), where they are not parametrically continuous;
    // there R(z,gamma) R(x,alpha) R(y,beta) is used, which is far from its own lock.
    void gripper(const Frame& f)
    {
        const int joint = n_ - 1;
        const std::string i = num(n_);
        const Eigen::Matrix3d Rrel = f.R.transpose() * tool_.linear();
        const Eigen::Vector3d local = f.R.transpose() * (tool_.translation() - f.o);
        const Eigen::Vector3d rpy = matrix_to_rpy(Rrel);  // Rrel = Rz(gamma) Ry(beta) Rx(alpha)
        const bool zxy = std::abs(std::cos(rpy[1])) < kParallelTolerance;
        double gamma = rpy[2];
        double beta = rpy[1];
        double alpha = rpy[0];
        if (zxy) {
            // Rrel = Rz(gamma) Rx(alpha) Ry(beta): its last row is (-ca sb, sa, ca cb).
            alpha = std::asin(std::clamp(Rrel(2, 1), -1.0, 1.0));
            beta = std::atan2(-Rrel(2, 0), Rrel(2, 2));
            gamma = std::atan2(-Rrel(0, 1), Rrel(1, 1));
        }
        const auto rotations = [&]() {
            if (zxy) {
                out_.add(Factor::rot(Axis::X, alpha), "alpha" + i, "gripper");
                out_.add(Factor::rot(Axis::Y, beta), "beta" + i, "gripper");
            } else {
                out_.add(Factor::rot(Axis::Y, beta), "beta" + i, "gripper");
                out_.add(Factor::rot(Axis::X, alpha), "alpha" + i, "gripper");
            }
        };
        if (!prismatic(joint)) {
            const Eigen::Vector3d abc = Rrel.transpose() * local;
            out_.add(Factor::rot(Axis::Z, gamma), "gamma" + i, "gripper", joint);
            out_.add(Factor::joint_motion(joint));
            rotations();
            out_.add(Factor::trans(Axis::Z, abc.z()), "c" + i, "gripper");
            out_.add(Factor::trans(Axis::Y, abc.y()), "b" + i, "gripper");
            out_.add(Factor::trans(Axis::X, abc.x()), "a" + i, "gripper");
        } else {
            out_.add(Factor::trans(Axis::Z, local.z()), "c" + i, "gripper", joint);
            out_.add(Factor::joint_motion(joint));
            out_.add(Factor::trans(Axis::Y, local.y()), "b" + i, "gripper");
            out_.add(Factor::trans(Axis::X, local.x()), "a" + i, "gripper");
            out_.add(Factor::rot(Axis::Z, gamma), "gamma" + i, "gripper");
            rotations();
        }
    }

    // The joint offsets first, so they stay explicit (ED&H's point, Sec. 7) and each
    // prismatic joint loses two translations (Sec. 5); then chain order, except that
    // with G < 6 the gripper's translations precede its rotations, which gives the
    // unseen terms to rotations and keeps the tool point in Cartesian terms.
    void order()
    {
        const int m = static_cast<int>(out_.params.size());
        const auto pick = [&](auto keep) {
            for (int k = 0; k < m; ++k) {
                if (keep(out_.params[static_cast<size_t>(k)])) {
                    out_.order.push_back(k);
                }
            }
        };
        const bool partial = robot_.G() < 6;
        const auto late = [partial](const Parameter& p) {
            return partial && p.frame == "gripper" && p.kind == ParamKind::Rotation && p.joint_offset < 0;
        };
        pick([](const Parameter& p) { return p.joint_offset >= 0; });
        pick([&](const Parameter& p) { return p.joint_offset < 0 && !late(p); });
        pick([&](const Parameter& p) { return late(p); });
    }

    const Robot& robot_;
    int n_;
    double L_;
    std::vector<Line> lines_;              ///< joint axes at q = 0 (prismatic ones relocated)
    std::vector<Eigen::Vector3d> xref_;    ///< the description's x axis of each joint frame
    std::vector<Eigen::Vector3d> pr_origin_;  ///< per prismatic joint before a parallel axis: its PR frame origin
    Eigen::Isometry3d tool_;
    Candidates out_;
};

}  // namespace

Candidates edh_candidates(const Robot& robot)
{
    Candidates c = EdhBuilder(robot).build();
    // The rebuilt frames must give the description's kinematics exactly.
    const Chain nom = nominal_chain(robot);
    const double L = length_scale(robot);
    const std::vector<Eigen::VectorXd> qs = sample_configurations(robot, 4, 0xed4ULL);
    for (const Eigen::VectorXd& q : qs) {
        const Eigen::Isometry3d a = nom.fk(q);
        const Eigen::Isometry3d b = c.chain.fk(q);
        const double dp = (a.translation() - b.translation()).norm();
        const double dr = (a.linear() - b.linear()).norm();
        if (!(dp <= 1e-9 * L && dr <= 1e-9)) {
            throw ComputeError("edh: internal: the rebuilt frames of " + robot.name +
                               " do not reproduce its nominal kinematics");
        }
    }
    return c;
}

}  // namespace rcal
