/* Closed-loop poles of an RST design on the sampled double integrator (orthoglide_control.analysis):
 * A = 1 - 2z⁻¹ + z⁻², B = Te²/2 (1 + z⁻¹), an extra loop delay of `delay` samples, and the
 * characteristic polynomial P_c = Δ A S + z^-(1+delay) B R. Used to refuse a user design (rst_file)
 * that is unstable on the host's delay, as the Python flavour does. Initialisation only. */
#ifndef ORTHOGLIDE_RST_POLES_H
#define ORTHOGLIDE_RST_POLES_H

#include "rst.h"

/* Largest |z| of the closed-loop poles (roots of z^n P_c(z⁻¹)); 0 when P_c has degree 0.
 * Aberth-Ehrlich iteration in double precision, polished by Newton steps. */
double rst_largest_pole(const rst_design *d, int delay);

#endif
