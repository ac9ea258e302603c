/* The legs' rods as the camera sees them (rod.h). */
#include "vision/rod.h"

#include <string.h>

#define NP LINDY_NPOSE

int lindy_rod_count(const lindy_model_t *m, int leg)
{
    if (!m || leg < 0 || leg >= m->nleg) return 0;
    return m->p.leg[leg].type == LINDY_LEG_RSS && m->leg_nchain[leg] == LINDY_MAX_CHAIN ? 2 : 0;
}

void lindy_rod_end(const lindy_model_t *m, const lindy_kin_t *k, int leg, int rod, lindy_real_t b[3])
{
    /* The parallelogram's two rods lie either side of the A-B line, along z_pi. */
    const lindy_real_t s = (rod ? LINDY_R(0.5) : LINDY_R(-0.5)) * m->p.leg[leg].rod_spacing_m;
    for (int c = 0; c < 3; c++) b[c] = k->b[leg][c] + s * m->p.leg[leg].axis[c];
}

void lindy_rod_points(const lindy_model_t *m, const lindy_kin_t *k, int leg, int rod, lindy_real_t a[3], lindy_real_t b[3])
{
    lindy_rod_end(m, k, leg, rod, b);
    const lindy_real_t *ka = k->ke[m->leg_ke[leg][1]].a;
    for (int c = 0; c < 3; c++) a[c] = ka[c] + (b[c] - k->b[leg][c]);
}

int lindy_rod_edges(const lindy_model_t *m, const lindy_camera_t *cam, const lindy_kin_t *k, int leg, int rod,
                    lindy_edge_kin_t *ek)
{
    const int e = m->leg_ke[leg][1];
    lindy_real_t b[3], lb[3 * NP], mx[3 * NP] = { 0 };
    lindy_rod_end(m, k, leg, rod, b);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < NP; j++) {
            lindy_real_t s = 0;
            for (int l = 0; l < LINDY_NPOSE6; l++) s += k->lb6[leg][i * LINDY_NPOSE6 + l] * k->t64[l * NP + j];
            lb[i * NP + j] = s; /* L_B X4 = L_B6 6T4 (2.141), (3.79) */
        }
    if (m->ke[e].comp_x >= 0) memcpy(mx, k->comp[m->ke[e].comp_x].m4, sizeof mx);
    return lindy_edge_kin(cam, k->ke[e].x, b, m->p.leg[leg].rod_radius_m, mx, lb, ek);
}
