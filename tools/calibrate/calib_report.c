/* lindy-calibrate's report (calib_report.h). */
#include "calib_report.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "../run/run_json.h"

static void hold_resid(const lindy_calib_refine_t *r, const lindy_calib_hold_t *h, double *rms, int *n, int *in)
{
    double s2 = 0;
    *n = *in = 0;
    for (int k = 0; k < 2; k++) {
        if (h->entry[k] < 0) continue;
        const lindy_calib_pose_resid_t *pr = &r->pose[h->entry[k]];
        s2 += (double)pr->rms * (double)pr->rms * pr->ninliers;
        *n += pr->nresid;
        *in += pr->ninliers;
    }
    *rms = *in ? sqrt(s2 / *in) : NAN;
}

int lindy_calib_write_json(const char *path, const char *scenario_file, const lindy_calib_scen_t *sc, int set_entries,
                           const lindy_calib_plan_t *plan, const lindy_calib_collect_t *c1, const lindy_calib_collect_t *col,
                           const lindy_calib_est_t *e1, const lindy_calib_est_t *e, const lindy_camera_params_t *truth,
                           const lindy_camera_params_t *believed, int rc_c2f, const lindy_calib_c2f_t *off,
                           const lindy_camera_params_t *fine, double wall_s)
{
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    lindy_json_nonfinite_t nf;
    memset(&nf, 0, sizeof nf);
    const lindy_calib_refine_t *r = e->ref;
    fprintf(f, "{\n  \"scenario_file\": ");
    lindy_json_string(f, scenario_file);
    fprintf(f, ",\n  \"name\": ");
    lindy_json_string(f, sc->name);
    fprintf(f, ",\n  ");
    lindy_json_field(f, &nf, 1, "extrinsic_err_rot_deg", "%.6g", lindy_calib_rot_err_deg(e->cam.rot, truth->rot));
    lindy_json_field(f, &nf, 0, "extrinsic_err_pos_m", "%.6g", lindy_calib_pos_err_m(e->cam.pos_m, truth->pos_m));
    lindy_json_field(f, &nf, 0, "residual_px_rms", "%.6g", (double)r->rms);
    lindy_json_field(f, &nf, 0, "condition_number", "%.6g", (double)e->lin.cond);
    lindy_json_field(f, &nf, 0, "condition_number_planned", "%.6g", (double)plan->cond);
    fprintf(f, ",\n  \"poses\": %d, \"poses_planned\": %d, \"poses_unreached\": %d, \"poses_without_edges\": ", col->reached,
            plan->nchosen, col->unreached);
    int noedge = 0;
    for (int i = 0; i < col->nplanned; i++) noedge += col->hold[i].reached && col->hold[i].edges == 0;
    fprintf(f, "%d,\n  \"candidates\": {\"kept\": %d, \"unreachable\": %d, \"out_of_view\": %d},\n", noedge, plan->ncand,
            plan->unreachable, plan->unseen);
    fprintf(f, "  \"images\": {\"frames\": %d, \"windows_without_edges\": %d, \"rods_searched\": %d, \"rods_without_both_edges\": %d, "
               "\"edges\": %d, \"set_entries\": %d},\n",
            col->frames, col->windows_empty, col->rods_tried, col->rods_missed, col->edges, set_entries);
    fprintf(f, "  \"outliers\": %d, \"residuals\": %d, \"refine_iterations\": %d, \"refine_start\": ", r->nresid - r->ninliers,
            r->nresid, r->iterations);
    lindy_json_string(f, e->start);
    fprintf(f, ",\n  \"believed\": {");
    lindy_json_field(f, &nf, 1, "err_rot_deg", "%.6g", lindy_calib_rot_err_deg(believed->rot, truth->rot));
    lindy_json_field(f, &nf, 0, "err_pos_m", "%.6g", lindy_calib_pos_err_m(believed->pos_m, truth->pos_m));
    fprintf(f, "},\n  \"linear\": {");
    lindy_json_field(f, &nf, 1, "err_rot_deg", "%.6g", lindy_calib_rot_err_deg(e->lin.rot, truth->rot));
    lindy_json_field(f, &nf, 0, "err_pos_m", "%.6g", lindy_calib_pos_err_m(e->lin.pos_m, truth->pos_m));
    lindy_json_field(f, &nf, 0, "rmse_4_1_m", "%.6g", (double)e->lin.rmse_m);
    fprintf(f, ", \"status\": ");
    lindy_json_string(f, lindy_calib_status_name(e->rc_lin));
    fprintf(f, "},\n  \"first_pass\": {");
    lindy_json_field(f, &nf, 1, "err_rot_deg", "%.6g", lindy_calib_rot_err_deg(e1->cam.rot, truth->rot));
    lindy_json_field(f, &nf, 0, "err_pos_m", "%.6g", lindy_calib_pos_err_m(e1->cam.pos_m, truth->pos_m));
    lindy_json_field(f, &nf, 0, "residual_px_rms", "%.6g", (double)e1->ref->rms);
    fprintf(f, ", \"edges\": %d, \"rods_without_both_edges\": %d},\n", c1->edges, c1->rods_missed);
    fprintf(f, "  \"coarse_to_fine\": {\"status\": ");
    lindy_json_string(f, lindy_calib_status_name(rc_c2f));
    if (rc_c2f == LINDY_OK) {
        fprintf(f, ", ");
        lindy_json_field(f, &nf, 1, "offset_deg", "%.6g", (double)off->angle_rad / LINDY_CALIB_RAD_PER_DEG);
        lindy_json_field(f, &nf, 0, "rms_m", "%.6g", (double)off->rms_m);
        lindy_json_field(f, &nf, 0, "err_rot_deg", "%.6g", lindy_calib_rot_err_deg(fine->rot, truth->rot));
        lindy_json_field(f, &nf, 0, "err_pos_m", "%.6g", lindy_calib_pos_err_m(fine->pos_m, truth->pos_m));
    }
    fprintf(f, "},\n  \"intrinsics\": {\"mode\": ");
    lindy_json_string(f, sc->intr_auto ? "auto" : lindy_calib_intr_name(sc->free_intr));
    fprintf(f, ", \"refined\": ");
    lindy_json_string(f, lindy_calib_intr_name(e->free_intr));
    fprintf(f, ", ");
    lindy_json_field(f, &nf, 1, "auto_sigmas", "%.4g", e->intr_z);
    lindy_json_field(f, &nf, 0, "err_focal_px", "%.6g", lindy_calib_focal_err_px(&e->cam, truth));
    lindy_json_field(f, &nf, 0, "err_center_px", "%.6g", lindy_calib_center_err_px(&e->cam, truth));
    lindy_json_field(f, &nf, 0, "err_k1", "%.6g", fabs((double)(e->cam.k1 - truth->k1)));
    lindy_json_field(f, &nf, 0, "believed_err_focal_px", "%.6g", lindy_calib_focal_err_px(believed, truth));
    lindy_json_field(f, &nf, 0, "believed_err_center_px", "%.6g", lindy_calib_center_err_px(believed, truth));
    lindy_json_field(f, &nf, 0, "believed_err_k1", "%.6g", fabs((double)(believed->k1 - truth->k1)));
    const lindy_camera_params_t *cams[] = { believed, &e->cam, truth };
    const char *names[] = { "believed", "estimated", "truth" };
    for (int k = 0; k < 3; k++) {
        fprintf(f, ",\n    \"%s\": {", names[k]);
        lindy_json_field(f, &nf, 1, "fx", "%.6f", (double)cams[k]->fx);
        lindy_json_field(f, &nf, 0, "fy", "%.6f", (double)cams[k]->fy);
        lindy_json_field(f, &nf, 0, "cx", "%.6f", (double)cams[k]->cx);
        lindy_json_field(f, &nf, 0, "cy", "%.6f", (double)cams[k]->cy);
        lindy_json_field(f, &nf, 0, "k1", "%.6g", (double)cams[k]->k1);
        fprintf(f, "}");
    }
    fprintf(f, "},\n  \"sigma\": {");
    lindy_json_field(f, &nf, 1, "rot_rad", "%.4g", (double)r->sigma[LINDY_CALIB_P_ROT]);
    lindy_json_field(f, &nf, 0, "pos_m", "%.4g", (double)r->sigma[LINDY_CALIB_P_POS]);
    lindy_json_field(f, &nf, 0, "fx_px", "%.4g", (double)r->sigma[LINDY_CALIB_P_FX]);
    lindy_json_field(f, &nf, 0, "cx_px", "%.4g", (double)r->sigma[LINDY_CALIB_P_CX]);
    lindy_json_field(f, &nf, 0, "k1", "%.4g", (double)r->sigma[LINDY_CALIB_P_K1]);
    fprintf(f, "},\n  \"per_pose\": [");
    for (int i = 0, first = 1; i < col->nplanned; i++) {
        const lindy_calib_hold_t *h = &col->hold[i];
        double rms;
        int n, in;
        hold_resid(r, h, &rms, &n, &in);
        fprintf(f, "%s\n    {\"pose\": %d, \"planned\": [%.6f, %.6f, %.6f], \"reached\": %d, ", first ? "" : ",", i + 1,
                plan->pose[i][0], plan->pose[i][1], plan->pose[i][2], h->reached);
        first = 0;
        lindy_json_field(f, &nf, 1, "hold_start_s", "%.4f", h->t0_s);
        lindy_json_field(f, &nf, 0, "hold_end_s", "%.4f", h->t1_s);
        lindy_json_field(f, &nf, 0, "reach_err_m", "%.3g", h->err_m);
        fprintf(f, ", \"frames\": %d, \"windows_without_edges\": %d, \"rods_without_both_edges\": %d, \"edges\": %d, "
                   "\"residuals\": %d, \"inliers\": %d, ",
                h->frames, h->windows_empty, h->rods_missed, h->edges, n, in);
        lindy_json_field(f, &nf, 1, "residual_px_rms", "%.5g", rms);
        fprintf(f, "}");
    }
    fprintf(f, "\n  ],\n  \"wall_s\": %.2f,\n  \"nonfinite\": ", wall_s);
    lindy_json_nonfinite_list(f, &nf);
    fprintf(f, "\n}\n");
    return fclose(f) ? -1 : 0;
}

void lindy_calib_print_summary(const lindy_calib_collect_t *col, const lindy_calib_est_t *e, const lindy_camera_params_t *truth,
                               const lindy_camera_params_t *believed, int intr_auto, const char *out)
{
    char intr_mode[64] = "";
    if (intr_auto) snprintf(intr_mode, sizeof intr_mode, ", auto: %.1f standard deviations", e->intr_z);
    const lindy_calib_refine_t *r = e->ref;
    printf("lindy-calibrate: %d of %d poses taken (%d not reached), %d edges in %d windows (%d windows and %d rods without "
           "both edges), %d outliers of %d residuals\n",
           col->reached, col->nplanned, col->unreached, col->edges, col->frames, col->windows_empty, col->rods_missed,
           r->nresid - r->ninliers, r->nresid);
    printf("  believed camera  %.4f deg  %.3f mm off\n", lindy_calib_rot_err_deg(believed->rot, truth->rot), 1e3 * lindy_calib_pos_err_m(believed->pos_m, truth->pos_m));
    printf("  linear (4.1-4.8) %.4f deg  %.3f mm off, condition number %.4g\n", lindy_calib_rot_err_deg(e->lin.rot, truth->rot),
           1e3 * lindy_calib_pos_err_m(e->lin.pos_m, truth->pos_m), (double)e->lin.cond);
    printf("  refined          %.4f deg  %.3f mm off, residual %.3f px rms (%d iterations)\n", lindy_calib_rot_err_deg(e->cam.rot, truth->rot),
           1e3 * lindy_calib_pos_err_m(e->cam.pos_m, truth->pos_m), (double)r->rms, r->iterations);
    printf("  intrinsics (%s refined%s): focal %.3f px off (believed %.3f), principal point %.3f px (believed %.3f), k1 %.2e (believed "
           "%.2e)\n",
           lindy_calib_intr_name(e->free_intr), intr_mode, lindy_calib_focal_err_px(&e->cam, truth), lindy_calib_focal_err_px(believed, truth), lindy_calib_center_err_px(&e->cam, truth),
           lindy_calib_center_err_px(believed, truth), fabs((double)(e->cam.k1 - truth->k1)), fabs((double)(believed->k1 - truth->k1)));
    printf("  %s/calibration.ini  %s/calibration.json  %s/residuals.png\n", out, out, out);
}

