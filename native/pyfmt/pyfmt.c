/* See pyfmt.h. No allocation: callers pass their buffers. */
#include "pyfmt.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char *special(char *buf, size_t size, double x)
{
    if (isnan(x))
        snprintf(buf, size, "nan");
    else
        snprintf(buf, size, x < 0 ? "-inf" : "inf");
    return buf;
}

char *py_repr(char *buf, size_t size, double x)
{
    char tmp[40], digits[20];
    int precision, exponent, n = 0;
    const char *p;
    if (!isfinite(x))
        return special(buf, size, x);
    /* shortest number of significant digits that reads back as x (what Python's repr uses) */
    for (precision = 1; precision <= 17; precision++) {
        snprintf(tmp, sizeof tmp, "%.*e", precision - 1, x);
        if (strtod(tmp, NULL) == x)
            break;
    }
    /* tmp = [-]d[.ddd]e±XX */
    p = tmp;
    if (*p == '-')
        p++;
    for (; *p && *p != 'e'; p++)
        if (*p >= '0' && *p <= '9')
            digits[n++] = *p;
    exponent = atoi(p + 1);
    while (n > 1 && digits[n - 1] == '0')
        n--;
    digits[n] = '\0';
    {
        const char *sign = signbit(x) ? "-" : "";
        char out[48];
        int k = 0, i;
        if (exponent < -4 || exponent >= 16) {
            k += snprintf(out + k, sizeof out - k, "%s%c", sign, digits[0]);
            if (n > 1)
                k += snprintf(out + k, sizeof out - k, ".%s", digits + 1);
            snprintf(out + k, sizeof out - k, "e%c%02d", exponent < 0 ? '-' : '+', abs(exponent));
        } else if (exponent < 0) {
            k += snprintf(out + k, sizeof out - k, "%s0.", sign);
            for (i = 0; i < -exponent - 1; i++)
                out[k++] = '0';
            snprintf(out + k, sizeof out - k, "%s", digits);
        } else {
            k += snprintf(out + k, sizeof out - k, "%s", sign);
            for (i = 0; i <= exponent; i++)
                out[k++] = i < n ? digits[i] : '0';
            out[k++] = '.';
            if (n > exponent + 1)
                snprintf(out + k, sizeof out - k, "%s", digits + exponent + 1);
            else
                snprintf(out + k, sizeof out - k, "0");
        }
        snprintf(buf, size, "%s", out);
    }
    return buf;
}

char *py_g(char *buf, size_t size, double x, int digits)
{
    if (!isfinite(x))
        return special(buf, size, x);
    snprintf(buf, size, "%.*g", digits, x);
    return buf;
}
