/* Greedy choice of the calibration poses by the conditioning of (4.5) (calib_select.h). */
#include "calib_select.h"

#include <math.h>
#include <string.h>

#include "calib_la.h"
#include "calib_linear.h"

#define NX LINDY_CALIB_NX

typedef struct {
    int rank;
    lindy_real_t cond, logvol;
} score_t;

static score_t score_of(const lindy_calib_qr_t *q)
{
    lindy_real_t r[NX * NX], sv[NX];
    lindy_calib_qr_rmat(q, r);
    lindy_calib_svd(r, NX, sv, NULL);
    score_t s = { 0, (lindy_real_t)INFINITY, 0 };
    /* Rank relative to the largest singular value, at a threshold well above rounding. */
    for (int k = 0; k < NX && sv[k] > LINDY_R(1e-9) * sv[0]; k++) {
        s.rank++;
        s.logvol += (lindy_real_t)log(sv[k]);
    }
    if (s.rank == NX) s.cond = lindy_calib_cond(sv, NX);
    return s;
}

static int better(const score_t *a, const score_t *b)
{
    if (a->rank != b->rank) return a->rank > b->rank;
    if (a->rank == NX) return a->cond < b->cond;
    return a->logvol > b->logvol;
}

static int same_pose(const lindy_calib_pose_t *a, const lindy_calib_pose_t *b)
{
    for (int i = 0; i < LINDY_NPOSE; i++)
        if ((lindy_real_t)fabs(a->pose[i] - b->pose[i]) > LINDY_R(1e-9)) return 0;
    return 1;
}

int lindy_calib_select(const lindy_calib_set_t *cand, int want, lindy_calib_points_t pts, lindy_real_t rcond,
                       lindy_calib_selection_t *out)
{
    if (cand == NULL || out == NULL || cand->npose < 0 || cand->npose > LINDY_CALIB_MAX_POSES || want < 0 ||
        want > cand->npose || !(rcond >= 0))
        return LINDY_ERR_ARG;
    int rc = lindy_calib_check_set(cand, pts);
    if (rc != LINDY_OK) return rc;
    memset(out, 0, sizeof *out);

    lindy_calib_qr_t per_pose[LINDY_CALIB_MAX_POSES];
    for (int p = 0; p < cand->npose; p++) {
        (void)lindy_calib_qr_reset(&per_pose[p], NX);
        lindy_calib_linear_fold_pose(&cand->pose[p], pts, &per_pose[p]);
    }
    int taken[LINDY_CALIB_MAX_POSES] = { 0 };
    lindy_calib_qr_t acc;
    (void)lindy_calib_qr_reset(&acc, NX);
    for (int step = 0; step < want; step++) {
        int best = -1;
        score_t bs = { -1, (lindy_real_t)INFINITY, -(lindy_real_t)INFINITY };
        for (int p = 0; p < cand->npose; p++) {
            int dup = taken[p];
            for (int k = 0; k < out->n && !dup; k++) dup = same_pose(&cand->pose[p], &cand->pose[out->idx[k]]);
            if (dup) continue;
            lindy_calib_qr_t t = acc;
            lindy_calib_qr_merge(&t, &per_pose[p]);
            const score_t s = score_of(&t);
            if (best < 0 || better(&s, &bs)) {
                best = p;
                bs = s;
            }
        }
        if (best < 0) break; /* every remaining candidate repeats a chosen pose */
        taken[best] = 1;
        lindy_calib_qr_merge(&acc, &per_pose[best]);
        out->idx[out->n] = best;
        out->cond[out->n] = bs.cond;
        out->rank[out->n] = bs.rank;
        out->n++;
    }
    rc = lindy_calib_check_subset(cand, out->idx, out->n, pts);
    if (rc != LINDY_OK) return rc;
    if (out->n < want) return LINDY_CALIB_ERR_FEW_POSES;
    const lindy_real_t cond = out->cond[out->n - 1];
    if (!(cond * rcond <= LINDY_R(1.0))) return LINDY_CALIB_ERR_RANK;
    return LINDY_OK;
}
