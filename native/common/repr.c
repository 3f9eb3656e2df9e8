/* repr.c -- Python's repr() of a float, so that native messages read like the Python flavour's. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "repr.h"

/* Shortest "%.{p}e" that reads back to the same double, then laid out as Python does: plain
 * digits with at least one decimal for decimal exponents -4 <= e < 16, else d.ddde+XX. */
const char *model_repr(double value, char *buffer)
{
    char digits[40];
    char mantissa[24];
    int exponent = 0;
    int precision;
    size_t n = 0;
    size_t i;
    const char *c;
    char *out = buffer;

    if (isnan(value)) {
        strcpy(buffer, "nan");
        return buffer;
    }
    if (isinf(value)) {
        strcpy(buffer, value > 0 ? "inf" : "-inf");
        return buffer;
    }
    if (value == 0.0) {
        strcpy(buffer, signbit(value) ? "-0.0" : "0.0");
        return buffer;
    }
    for (precision = 0; precision < 17; precision++) {
        snprintf(digits, sizeof digits, "%.*e", precision, value);
        if (strtod(digits, NULL) == value) {
            break;
        }
    }
    /* digits is [-]d[.ddd]e[+-]xx: collect the significant digits and the exponent */
    c = digits;
    if (*c == '-') {
        *out++ = '-';
        c++;
    }
    for (; *c && *c != 'e'; c++) {
        if (*c != '.' && n < sizeof mantissa - 1) {
            mantissa[n++] = *c;
        }
    }
    mantissa[n] = '\0';
    if (*c == 'e') {
        exponent = atoi(c + 1);
    }
    while (n > 1 && mantissa[n - 1] == '0') { /* %.Ne may keep trailing zeros of an exact value */
        mantissa[--n] = '\0';
    }
    if (exponent >= -4 && exponent < 16) {
        if (exponent < 0) {
            *out++ = '0';
            *out++ = '.';
            for (i = 0; i < (size_t)(-exponent - 1); i++) {
                *out++ = '0';
            }
            memcpy(out, mantissa, n);
            out += n;
        } else {
            for (i = 0; i <= (size_t)exponent; i++) {
                *out++ = i < n ? mantissa[i] : '0';
            }
            *out++ = '.';
            if (n > (size_t)exponent + 1) {
                memcpy(out, mantissa + exponent + 1, n - (size_t)exponent - 1);
                out += n - (size_t)exponent - 1;
            } else {
                *out++ = '0';
            }
        }
        *out = '\0';
    } else {
        *out++ = mantissa[0];
        if (n > 1) {
            *out++ = '.';
            memcpy(out, mantissa + 1, n - 1);
            out += n - 1;
        }
        sprintf(out, "e%c%02d", exponent < 0 ? '-' : '+', exponent < 0 ? -exponent : exponent);
    }
    return buffer;
}
