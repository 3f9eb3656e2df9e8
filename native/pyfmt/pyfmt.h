/* Number formatting as Python prints it, so that the native FMUs log the same messages as the
 * pythonfmu ones: py_repr() is Python's repr(float) (shortest round-trip digits, exponent form
 * below 1e-4 and from 1e16 on), py_g() is Python's format(x, ".Ng"). */
#ifndef ORTHOGLIDE_PYFMT_H
#define ORTHOGLIDE_PYFMT_H

#include <stddef.h>

/* Write repr(x) into buf (size >= 32 is always enough); returns buf. */
char *py_repr(char *buf, size_t size, double x);

/* Write format(x, ".<digits>g") into buf; returns buf. */
char *py_g(char *buf, size_t size, double x, int digits);

#endif
