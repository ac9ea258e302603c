/* Zero-phase filtering and differentiation of lindy-identify's signals.
 *
 * The low-pass is a second-order Butterworth (bilinear transform, the cutoff
 * prewarped) run forward then backward (filtfilt): no phase lag, the squared
 * magnitude |H|^2 of the one pass, so -6 dB at the cutoff and 80 dB per
 * decade above. Each end is padded by reflection about its first / last
 * sample (3 / (cutoff / rate) samples, at most the signal's length less one)
 * so that the filter's start-up transient falls on the padding. Velocities
 * and accelerations are the central differences of the filtered positions,
 * (x[k+1] - x[k-1]) / 2h and (x[k+1] - 2 x[k] + x[k-1]) / h^2, one-sided at
 * the ends (which lindy-identify drops anyway). The torques go through the
 * same filter so that both sides of Gamma = Y pi see the same band.
 */
#ifndef LINDY_TOOLS_IDENT_SIGNAL_H
#define LINDY_TOOLS_IDENT_SIGNAL_H

/** x (n samples, stride) filtered in place at cutoff_hz for a sample rate rate_hz.
 *  0, or -1 (n < 4, a cutoff outside (0, rate / 2), no memory). */
int ident_filtfilt(double *x, int n, int stride, double cutoff_hz, double rate_hz);

/** First and second central differences of x (n samples, stride) at step h into d1, d2 (same stride). */
void ident_diff(const double *x, int n, int stride, double h, double *d1, double *d2);

#endif
