/* The wire's pose: see wire_pose.h. */
#include "wire_pose.h"

void lindy_wire_from_x4(const double x4[LINDY_WIRE_X4_DIM], double wire[LINDY_WIRE_POSE_DIM])
{
    wire[0] = x4[0];
    wire[1] = x4[1];
    wire[2] = x4[2];
    wire[3] = 0.0;
    wire[4] = 0.0;
    wire[5] = x4[3];
}

int lindy_wire_rot_ok(const double wire[LINDY_WIRE_POSE_DIM])
{
    const double pi = 3.14159265358979323846;
    const double *r = wire + 3;
    return r[0] * r[0] + r[1] * r[1] + r[2] * r[2] <= pi * pi + 1e-9;
}

int lindy_wire_to_x4(const double wire[LINDY_WIRE_POSE_DIM], double x4[LINDY_WIRE_X4_DIM])
{
    /* != rather than a tolerance: the sender's X4 gives exactly 0 (lindy_wire_from_x4) */
    if (wire[3] != 0.0 || wire[4] != 0.0) return -1;
    x4[0] = wire[0];
    x4[1] = wire[1];
    x4[2] = wire[2];
    x4[3] = wire[5];
    return 0;
}
