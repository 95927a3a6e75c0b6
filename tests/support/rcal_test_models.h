/* Sample robots for the firmware tests, and an independent 4x4 reference product.
 * Everything here is plain double arithmetic written separately from the firmware,
 * so comparing against it tests the firmware rather than itself. */
#ifndef RCAL_TEST_MODELS_H
#define RCAL_TEST_MODELS_H

#include <stdint.h>

#include "rcal/rcal_calibration.h"
#include "rcal/rcal_model.h"

/* One standard DH row: A = Rz(theta + q) Tz(d + q) Tx(a) Rx(alpha); q enters theta for
 * revolute and d for prismatic joints. Lengths in m, angles in rad. */
typedef struct {
    uint8_t type;
    double theta, d, a, alpha;
} rcal_test_dh_t;

/* A 4x4 homogeneous matrix, row-major. */
typedef struct {
    double m[16];
} rcal_test_mat4_t;

/* Reference FK: base * prod A_i(q_i) * tool (base/tool may be NULL for identity). */
void rcal_test_dh_fk(const rcal_test_dh_t* rows, uint32_t n, const double* q, const rcal_test_mat4_t* base,
                     const rcal_test_mat4_t* tool, rcal_test_mat4_t* out);

/* Compiles a DH table (with optional base and tool) into an rcal_model_t. */
void rcal_test_model_from_dh(rcal_model_t* model, const rcal_test_dh_t* rows, uint32_t n,
                             const rcal_test_mat4_t* base, const rcal_test_mat4_t* tool);

/* A compiled chain in double precision, the tests' independent truth:
 * world_T_tool(q) = link[0] M_1(q_1) link[1] ... M_n(q_n) link[n] (as rcal_model.h). */
typedef struct {
    uint32_t joint_count;
    uint8_t joint_type[RCAL_MAX_JOINTS];
    rcal_test_mat4_t link[RCAL_MAX_JOINTS + 1];
} rcal_test_chain_t;

/* The same compilation as rcal_test_model_from_dh, kept in double. */
void rcal_test_chain_from_dh(rcal_test_chain_t* chain, const rcal_test_dh_t* rows, uint32_t n,
                             const rcal_test_mat4_t* base, const rcal_test_mat4_t* tool);

/* Rounds a double chain into the firmware's model. */
void rcal_test_model_from_chain(rcal_model_t* model, const rcal_test_chain_t* chain);

/* Reference FK of a double chain by plain 4x4 products. */
void rcal_test_chain_fk(const rcal_test_chain_t* chain, const double* q, rcal_test_mat4_t* out);

/* A "true robot": every link of in followed by Tx Ty Tz (each uniform in
 * +-max_translation [m]) and Rx Ry Rz (each uniform in +-max_rotation [rad]). */
void rcal_test_chain_perturb(const rcal_test_chain_t* in, uint64_t* rng, double max_translation,
                             double max_rotation, rcal_test_chain_t* out);

/* Elementary 4x4 matrices and products. */
void rcal_test_mat4_identity(rcal_test_mat4_t* out);
void rcal_test_mat4_mul(const rcal_test_mat4_t* a, const rcal_test_mat4_t* b, rcal_test_mat4_t* out);
void rcal_test_mat4_rot(char axis, double angle, rcal_test_mat4_t* out);
void rcal_test_mat4_trans(double x, double y, double z, rcal_test_mat4_t* out);
void rcal_test_transform_from_mat4(const rcal_test_mat4_t* m, rcal_transform_t* out);

/* A calibration record for a robot whose nominal chain is nominal and whose true
 * geometry is truth: rcal_calibration_init on the rounded nominal chain, calibrated =
 * rounded truth, task_dim = g. The rounded nominal chain goes to robot (may be NULL). */
void rcal_test_calibration(rcal_calibration_t* cal, rcal_model_t* robot, const rcal_test_chain_t* nominal,
                           const rcal_test_chain_t* truth, uint32_t g, uint64_t model_hash);

/* Deterministic uniform numbers in [lo, hi) (xorshift64*; same sequence everywhere). */
double rcal_test_uniform(uint64_t* state, double lo, double hi);

/* Sample tables (standard DH). */
extern const rcal_test_dh_t rcal_test_planar2r[2];   /* l1 = 0.7, l2 = 0.4 */
extern const rcal_test_dh_t rcal_test_planar3r[3];   /* l = 0.5, 0.3, 0.2 */
extern const rcal_test_dh_t rcal_test_puma560[6];    /* Corke's PUMA 560 */
extern const rcal_test_dh_t rcal_test_stanford[6];   /* RRPRRR */
extern const rcal_test_dh_t rcal_test_mixed8[8];     /* RPRRPRRR, RCAL_MAX_JOINTS = 8 */
extern const rcal_test_dh_t rcal_test_seed5[5];      /* tests/data/robots/seed5.yaml, tool 161 mm */
extern const rcal_test_dh_t rcal_test_iiwa7[7];      /* KUKA LBR iiwa 14 R820, 7R redundant */

#endif /* RCAL_TEST_MODELS_H */
