/* lindy-identify's outputs (ident_report.h). */
#include "ident_report.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A number, or null when not finite (JSON has no NaN). */
static void num(FILE *f, const char *fmt, double v)
{
    if (isfinite(v)) fprintf(f, fmt, v);
    else fputs("null", f);
}

static void arr(FILE *f, const double *v, int n)
{
    fputc('[', f);
    for (int i = 0; i < n; i++) {
        if (i) fputs(", ", f);
        num(f, "%.6g", v[i]);
    }
    fputc(']', f);
}

static void str(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"' || *s == '\\') fprintf(f, "\\%c", *s);
        else if ((unsigned char)*s < 0x20) fprintf(f, "\\u%04x", (unsigned char)*s);
        else fputc(*s, f);
    }
    fputc('"', f);
}

static void track(FILE *f, const char *name, const ident_track_t *t, int last)
{
    fprintf(f, "    \"%s\": {\"completed\": %s, \"pos_err_mean_m\": ", name, t->ok ? "true" : "false");
    num(f, "%.6g", t->pos_mean_m);
    fputs(", \"pos_err_max_m\": ", f);
    num(f, "%.6g", t->pos_max_m);
    fputs(", \"rot_err_mean_deg\": ", f);
    num(f, "%.6g", t->rot_mean_deg);
    fputs(", \"verdict\": ", f);
    str(f, t->verdict);
    fprintf(f, "}%s\n", last ? "" : ",");
}

int ident_report_json(const char *path, const ident_report_t *r)
{
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    const ident_excite_t *e = r->ex;
    fputs("{\n  \"scenario_file\": ", f);
    str(f, r->scenario);
    fputs(",\n  \"robot\": ", f);
    str(f, r->robot);
    fprintf(f, ",\n  \"seed\": %llu,\n  \"condition_number\": ", r->seed);
    num(f, "%.6g", r->fit->cond);
    fputs(",\n  \"condition_number_planned\": ", f);
    num(f, "%.6g", e->chosen >= 0 ? e->cand[e->chosen].cond : NAN);
    fprintf(f, ",\n  \"condition_number_note\": \"2-norm, base regressor with unit-norm columns; planned: the chosen "
               "candidate sampled every 10 ms on the nominal model; condition_number: the measured excitation, weighted\",\n");
    fprintf(f, "  \"excitation\": {\"chosen\": %d, \"candidates\": [", e->chosen);
    for (int c = 0; c < e->ncand; c++) {
        fprintf(f, "%s\n    {\"cond\": ", c ? "," : "");
        num(f, "%.6g", e->cand[c].cond);
        fputs(", \"torque_frac\": ", f);
        num(f, "%.4g", e->cand[c].torque_frac);
        fputs(", \"duration_s\": ", f);
        num(f, "%.4g", e->cand[c].duration_s);
        fputs(", \"refused\": ", f);
        str(f, e->cand[c].why);
        fputc('}', f);
    }
    fputs("\n  ], \"trajectory\": ", f);
    str(f, e->traj);
    fprintf(f, "},\n  \"filter\": {\"kind\": \"2nd-order Butterworth, forward-backward (zero phase), central differences\", "
               "\"cutoff_hz\": %g, \"rate_hz\": 500, \"torques\": \"unfiltered, at their refresh instants\", \"torque_period_cycles\": %d, "
               "\"state_shift_cycles\": %g, \"dropped_each_end\": %d, \"vmin_radps\": %g},\n",
            r->cutoff_hz, r->tau_period, r->shift, r->skip, r->vmin);
    fprintf(f, "  \"samples\": %d, \"dropped_after_gap\": %ld, \"parameters_total\": %d, \"base_parameters\": %d,\n", r->samples,
            r->dropped_after_gap, r->lay->np, r->base->rank);
    fputs("  \"observer_vs_encoders_rms\": {\"pos_m\": ", f);
    num(f, "%.4g", r->obs_rms_m);
    fputs(", \"rot_rad\": ", f);
    num(f, "%.4g", r->obs_rms_rad);
    fputs("},\n  \"encoders_pose_vs_plant_rms_m\": ", f);
    num(f, "%.4g", r->fkm_rms_m);
    fputs(",\n  \"wls\": {\"sigma_nm\": ", f);
    arr(f, r->fit->sigma, 4);
    fputs(", \"rms_resid_nm\": ", f);
    arr(f, r->fit->rms_resid, 4);
    fprintf(f, "},\n  \"estimate\": {\"method\": \"%s\", \"prior_body_frac\": %g, \"prior_friction_frac\": %g", r->method,
            r->prior_body, r->prior_friction);
    fprintf(f, "},\n  \"feasibility\": {\"at_bound\": %d, \"exact\": %s, \"physical\": %s, \"beta_rel_err\": ", r->fe->nbound,
            r->fe->exact ? "true" : "false", r->fe->physical ? "true" : "false");
    num(f, "%.3g", r->fe->beta_err);
    fputs("},\n  \"parameters\": [", f);
    for (int j = 0; j < r->lay->np; j++) {
        char name[LINDY_REGR_NAME_LEN];
        lindy_regr_par_name(r->lay, j, name, sizeof name);
        fprintf(f, "%s\n    {\"name\": \"%s\", \"base\": %s, \"at_bound\": %s, \"nominal\": ", j ? "," : "", name,
                r->base->is_base[j] ? "true" : "false", r->fe->at_bound[j] ? "true" : "false");
        num(f, "%.8g", r->pi_nom[j]);
        fputs(", \"estimate\": ", f);
        num(f, "%.8g", r->fe->pi[j]);
        fputs(", \"sd\": ", f);
        num(f, "%.4g", r->fe->pi_sd[j]);
        fputs(", \"truth\": ", f);
        num(f, "%.8g", r->pi_truth ? r->pi_truth[j] : NAN);
        fputc('}', f);
    }
    fputs("\n  ],\n  \"base\": [", f);
    for (int b = 0; b < r->base->rank; b++) {
        char name[LINDY_REGR_NAME_LEN];
        lindy_regr_par_name(r->lay, r->base->perm[b], name, sizeof name);
        fprintf(f, "%s\n    {\"name\": \"%s\", \"estimate\": ", b ? "," : "", name);
        num(f, "%.8g", r->fit->beta[b]);
        fputs(", \"sd\": ", f);
        num(f, "%.4g", r->fit->beta_sd[b]);
        fputc('}', f);
    }
    fputs("\n  ],\n  \"validation\": {\n    \"reference\": \"the plant's applied torques on its exact motion (NRMSE per motor: "
          "rms error over the torque's range, thesis (4.18))\",\n    \"nrmse_nominal_max\": ", f);
    num(f, "%.6g", r->nrmse_nom_max);
    fputs(", \"nrmse_identified_max\": ", f);
    num(f, "%.6g", r->nrmse_id_max);
    fputs(", \"nrmse_truth_max\": ", f);
    num(f, "%.6g", r->nrmse_truth_max);
    fputs(",\n    \"nrmse_nominal\": ", f);
    arr(f, r->nrmse_nom, 4);
    fputs(", \"nrmse_identified\": ", f);
    arr(f, r->nrmse_id, 4);
    fputs(", \"nrmse_truth\": ", f);
    arr(f, r->nrmse_truth, 4);
    fputs(",\n    \"measured\": {\"reference\": \"torque actual on the encoders' filtered motion\", \"nrmse_nominal_max\": ", f);
    num(f, "%.6g", r->meas_nom_max);
    fputs(", \"nrmse_identified_max\": ", f);
    num(f, "%.6g", r->meas_id_max);
    fputs(", \"nrmse_nominal\": ", f);
    arr(f, r->meas_nom, 4);
    fputs(", \"nrmse_identified\": ", f);
    arr(f, r->meas_id, 4);
    fputs("},\n    \"excitation_nrmse_nominal_max\": ", f);
    num(f, "%.6g", r->fit_nom_max);
    fputs(", \"excitation_nrmse_identified_max\": ", f);
    num(f, "%.6g", r->fit_id_max);
    fputs("\n  },\n  \"tracking\": {\n", f);
    track(f, "nominal", &r->track_nom, 0);
    track(f, "identified", &r->track_id, 0);
    track(f, "exact", &r->track_exact, 0);
    fputs("    \"ratio_identified_to_exact_mean\": ", f);
    num(f, "%.4g", r->track_id.pos_mean_m / r->track_exact.pos_mean_m);
    fputs(", \"ratio_nominal_to_exact_mean\": ", f);
    num(f, "%.4g", r->track_nom.pos_mean_m / r->track_exact.pos_mean_m);
    fprintf(f, "\n  },\n  \"wall_s\": %.2f\n}\n", r->wall_s);
    return fclose(f) ? -1 : 0;
}

static double dot(const double *a, const double *b, int n)
{
    double s = 0;
    for (int j = 0; j < n; j++) s += a[j] * b[j];
    return s;
}

int ident_report_csv(const char *path, const ident_stack_t *exact, const ident_stack_t *meas, const double *pi_nom,
                     const double *pi_id, double h)
{
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    const int nq = exact->nq, np = exact->np, ns = exact->rows / nq;
    fputs("t_s", f);
    static const char *const cols[] = { "tau_exact", "pred_nominal", "pred_identified" };
    (void)meas;
    for (int c = 0; c < 3; c++)
        for (int q = 0; q < nq; q++) fprintf(f, ",%s%d", cols[c], q + 1);
    fputc('\n', f);
    for (int i = 0; i < ns; i++) {
        fprintf(f, "%.4f", i * h);
        for (int q = 0; q < nq; q++) fprintf(f, ",%.6g", exact->tau[i * nq + q]);
        for (int q = 0; q < nq; q++) fprintf(f, ",%.6g", dot(&exact->y[(size_t)(i * nq + q) * (size_t)np], pi_nom, np));
        for (int q = 0; q < nq; q++) fprintf(f, ",%.6g", dot(&exact->y[(size_t)(i * nq + q) * (size_t)np], pi_id, np));
        fputc('\n', f);
    }
    return fclose(f) ? -1 : 0;
}

static double field(const char *text, const char *key)
{
    const char *p = strstr(text, key);
    if (!p) return NAN;
    p = strchr(p + strlen(key), ':');
    if (!p) return NAN;
    char *end;
    const double v = strtod(p + 1, &end);
    return end == p + 1 ? NAN : v;
}

void ident_track_read(const char *metrics_path, int exit_status, ident_track_t *t)
{
    memset(t, 0, sizeof *t);
    t->pos_mean_m = t->pos_max_m = t->rot_mean_deg = NAN;
    snprintf(t->verdict, sizeof t->verdict, "lindy-run exit %d", exit_status);
    FILE *f = fopen(metrics_path, "r");
    if (!f) return;
    static char text[1 << 20];
    const size_t n = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[n] = 0;
    const char *tr = strstr(text, "\"tracking\"");
    if (tr) {
        t->pos_mean_m = field(tr, "\"pos_err_mean_m\"");
        t->pos_max_m = field(tr, "\"pos_err_max_m\"");
        t->rot_mean_deg = field(tr, "\"rot_err_mean_deg\"");
    }
    const char *v = strstr(text, "\"verdict\"");
    if (v) v = strstr(v, "\"reason\"");
    if (v && (v = strchr(v + 8, ':')) && (v = strchr(v, '"'))) {
        const char *q = strchr(v + 1, '"');
        if (q) snprintf(t->verdict, sizeof t->verdict, "%.*s", (int)(q - v - 1), v + 1);
    }
    t->ok = exit_status == 0 && isfinite(t->pos_mean_m);
}
