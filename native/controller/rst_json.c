/* See rst_json.h. Recursive-descent parser over a NUL-terminated buffer; nesting depth is bounded. */
#if defined(__unix__) || defined(__APPLE__)
#define _POSIX_C_SOURCE 200809L
#endif
#include "rst_json.h"

#include <sys/stat.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_DEPTH 64
#define MAX_FILE (4L << 20)

typedef struct {
    const char *start, *p;
    char *msg;
    size_t size;
} parser;

static int error(parser *ps, const char *what)
{
    int line = 1, column = 1;
    const char *q;
    for (q = ps->start; q < ps->p; q++) {
        if (*q == '\n') {
            line++;
            column = 1;
        } else {
            column++;
        }
    }
    snprintf(ps->msg, ps->size, "%s: line %d column %d (char %ld)", what, line, column, (long)(ps->p - ps->start));
    return -1;
}

static void blank(parser *ps)
{
    while (*ps->p == ' ' || *ps->p == '\t' || *ps->p == '\n' || *ps->p == '\r')
        ps->p++;
}

static int literal(parser *ps, const char *word)
{
    size_t n = strlen(word);
    if (strncmp(ps->p, word, n) != 0)
        return 0;
    ps->p += n;
    return 1;
}

/* the character of the one-letter escape e (one of "\\/bfnrt) */
static char unescaped(char e)
{
    static const char letters[] = "bfnrt", characters[] = "\b\f\n\r\t";
    const char *at = strchr(letters, e);
    return at != NULL && e != '\0' ? characters[at - letters] : e;
}

/* a string; its characters into key when non-NULL, escapes resolved as Python's json does (so that
 * a key means the same in both flavours); a \u escape of no ASCII character other than NUL gives
 * '?', which makes the key unknown as it is in Python: every known key is plain ASCII */
static int string(parser *ps, char *key, size_t key_size)
{
    size_t n = 0;
    if (*ps->p != '"')
        return error(ps, "Expecting a string");
    ps->p++;
    while (*ps->p != '"') {
        char c = *ps->p;
        if (c == '\0' || (unsigned char)c < 0x20)
            return error(ps, "Unterminated string");
        if (c == '\\') {
            ps->p++;
            if (*ps->p == 'u') {
                unsigned code = 0;
                int i;
                for (i = 1; i <= 4; i++) {
                    const char h = ps->p[i];
                    if (h == '\0' || !strchr("0123456789abcdefABCDEF", h))
                        return error(ps, "Invalid \\u escape");
                    code = 16 * code + (unsigned)(h <= '9' ? h - '0' : (h | 0x20) - 'a' + 10);
                }
                ps->p += 4;
                c = code > 0 && code < 0x80 ? (char)code : '?';
            } else if (*ps->p && strchr("\"\\/bfnrt", *ps->p)) {
                c = unescaped(*ps->p);
            } else {
                return error(ps, "Invalid escape");
            }
        }
        if (key && n + 1 < key_size)
            key[n++] = c;
        ps->p++;
    }
    ps->p++;
    if (key)
        key[n] = '\0';
    return 0;
}

static int number(parser *ps, double *out)
{
    const char *q = ps->p;
    char *end;
    if (literal(ps, "NaN")) {
        *out = NAN;
        return 0;
    }
    if (literal(ps, "Infinity")) {
        *out = INFINITY;
        return 0;
    }
    if (literal(ps, "-Infinity")) {
        *out = -INFINITY;
        return 0;
    }
    /* JSON grammar: -?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)? */
    if (*q == '-')
        q++;
    if (*q == '0')
        q++;
    else if (*q >= '1' && *q <= '9')
        while (*q >= '0' && *q <= '9')
            q++;
    else
        return error(ps, "Expecting value");
    if (*q == '.') {
        q++;
        if (!(*q >= '0' && *q <= '9'))
            return error(ps, "Expecting digits after '.'");
        while (*q >= '0' && *q <= '9')
            q++;
    }
    if (*q == 'e' || *q == 'E') {
        q++;
        if (*q == '+' || *q == '-')
            q++;
        if (!(*q >= '0' && *q <= '9'))
            return error(ps, "Expecting exponent digits");
        while (*q >= '0' && *q <= '9')
            q++;
    }
    *out = strtod(ps->p, &end);  /* correctly rounded: Python's repr digits read back exactly */
    if (end != q)
        return error(ps, "Invalid number");
    ps->p = q;
    return 0;
}

static int value(parser *ps, int depth);

static int skip_container(parser *ps, int depth, char open, char close)
{
    if (depth > MAX_DEPTH)
        return error(ps, "Nesting too deep");
    ps->p++;  /* open */
    blank(ps);
    if (*ps->p == close) {
        ps->p++;
        return 0;
    }
    for (;;) {
        blank(ps);
        if (open == '{') {
            if (string(ps, NULL, 0))
                return -1;
            blank(ps);
            if (*ps->p != ':')
                return error(ps, "Expecting ':' delimiter");
            ps->p++;
            blank(ps);
        }
        if (value(ps, depth + 1))
            return -1;
        blank(ps);
        if (*ps->p == ',') {
            ps->p++;
            continue;
        }
        if (*ps->p == close) {
            ps->p++;
            return 0;
        }
        return error(ps, open == '{' ? "Expecting ',' delimiter or '}'" : "Expecting ',' delimiter or ']'");
    }
}

static int value(parser *ps, int depth)
{
    double x;
    blank(ps);
    switch (*ps->p) {
    case '{':
        return skip_container(ps, depth, '{', '}');
    case '[':
        return skip_container(ps, depth, '[', ']');
    case '"':
        return string(ps, NULL, 0);
    case 't':
        return literal(ps, "true") ? 0 : error(ps, "Expecting value");
    case 'f':
        return literal(ps, "false") ? 0 : error(ps, "Expecting value");
    case 'n':
        return literal(ps, "null") ? 0 : error(ps, "Expecting value");
    default:
        return number(ps, &x);
    }
}

/* an array of numbers into out[] (at most max); *count = its length */
static int number_array(parser *ps, const char *name, double *out, int max, int *count)
{
    int n = 0;
    blank(ps);
    if (*ps->p != '[') {
        snprintf(ps->msg, ps->size, "%s must be a sequence of real numbers", name);
        return -1;
    }
    ps->p++;
    blank(ps);
    if (*ps->p == ']') {
        ps->p++;
        *count = 0;
        return 0;
    }
    for (;;) {
        double x;
        blank(ps);
        if (*ps->p != '-' && !(*ps->p >= '0' && *ps->p <= '9') && *ps->p != 'N' && *ps->p != 'I') {
            snprintf(ps->msg, ps->size, "%s must be a sequence of real numbers", name);
            return -1;
        }
        if (number(ps, &x))
            return -1;
        if (n >= max) {
            snprintf(ps->msg, ps->size, "%s has more than %d coefficients, the most the controller FMUs accept",
                     name, max);
            return -1;
        }
        out[n++] = x;
        blank(ps);
        if (*ps->p == ',') {
            ps->p++;
            continue;
        }
        if (*ps->p == ']') {
            ps->p++;
            *count = n;
            return 0;
        }
        return error(ps, "Expecting ',' delimiter or ']'");
    }
}

int rst_parse_json(const char *text, rst_design *d, char *msg, size_t size)
{
    parser ps;
    char key[64];
    int seen_R = 0, seen_S = 0, seen_T = 0, seen_Te = 0, seen_counts = 0, counts_n = 0;
    double counts[4] = {0, 0, 0, 0}, t_lead = 0.0;
    ps.start = ps.p = text;
    ps.msg = msg;
    ps.size = size;
    memset(d, 0, sizeof *d);
    blank(&ps);
    if (*ps.p != '{') {
        if (*ps.p == '[' || *ps.p == '"' || *ps.p == '-' || (*ps.p >= '0' && *ps.p <= '9'))
            snprintf(msg, size, "the RST design must be a JSON object");
        else
            error(&ps, "Expecting value");
        return -1;
    }
    ps.p++;
    blank(&ps);
    if (*ps.p == '}') {
        ps.p++;
    } else {
        for (;;) {
            blank(&ps);
            if (string(&ps, key, sizeof key))
                return -1;
            blank(&ps);
            if (*ps.p != ':')
                return error(&ps, "Expecting ':' delimiter");
            ps.p++;
            blank(&ps);
            if (!strcmp(key, "R")) {
                if (number_array(&ps, "R", d->R, RST_MAX_COEFFS, &d->nR))
                    return -1;
                seen_R = 1;
            } else if (!strcmp(key, "S")) {
                if (number_array(&ps, "S", d->S, RST_MAX_COEFFS, &d->nS))
                    return -1;
                seen_S = 1;
            } else if (!strcmp(key, "T")) {
                if (number_array(&ps, "T", d->T, RST_MAX_COEFFS, &d->nT))
                    return -1;
                seen_T = 1;
            } else if (!strcmp(key, "counts")) {
                if (number_array(&ps, "counts", counts, 4, &counts_n))
                    return -1;
                seen_counts = 1;
            } else if (!strcmp(key, "Te") || !strcmp(key, "T_lead")) {
                double x;
                if (!(*ps.p == '-' || (*ps.p >= '0' && *ps.p <= '9') || *ps.p == 'N' || *ps.p == 'I')) {
                    snprintf(msg, size, "%s must be a number", key);
                    return -1;
                }
                if (number(&ps, &x))
                    return -1;
                if (key[1] == 'e') {
                    d->Te = x;
                    seen_Te = 1;
                } else {
                    t_lead = x;
                }
            } else if (value(&ps, 1)) {
                return -1;
            }
            blank(&ps);
            if (*ps.p == ',') {
                ps.p++;
                continue;
            }
            if (*ps.p == '}') {
                ps.p++;
                break;
            }
            return error(&ps, "Expecting ',' delimiter or '}'");
        }
    }
    blank(&ps);
    if (*ps.p != '\0')
        return error(&ps, "Extra data");
    if (!seen_R || !seen_S || !seen_T || !seen_Te) {
        snprintf(msg, size, "RST data lacks key '%s'", !seen_R ? "R" : !seen_S ? "S" : !seen_T ? "T" : "Te");
        return -1;
    }
    if (!(t_lead >= 0.0 && t_lead <= 1e6 && floor(t_lead) == t_lead)) {
        snprintf(msg, size, "T_lead must be an integer >= 0, got %g", t_lead);
        return -1;
    }
    d->T_lead = (int)t_lead;
    if (rst_check(d, msg, size))
        return -1;
    if (seen_counts && (counts_n != 3 || counts[0] != d->nR || counts[1] != d->nS || counts[2] != d->nT)) {
        if (counts_n == 3)
            snprintf(msg, size, "counts (%g, %g, %g) disagree with coefficients (%d, %d, %d)", counts[0], counts[1],
                     counts[2], d->nR, d->nS, d->nT);
        else
            snprintf(msg, size, "counts has %d entries, expected 3 (len R, len S, len T)", counts_n);
        return -1;
    }
    return 0;
}

int rst_read_json_file(const char *path, rst_design *d, char *msg, size_t size)
{
    FILE *file;
    char *text;
    long length;
    int rc;
#if defined(_WIN32)
    struct _stat info;
    if (_stat(path, &info) != 0 || !(info.st_mode & _S_IFREG)) {
#else
    struct stat info;
    if (stat(path, &info) != 0 || !S_ISREG(info.st_mode)) {
#endif
        snprintf(msg, size, "not a file");
        return -1;
    }
    file = fopen(path, "rb");
    if (file == NULL) {
        snprintf(msg, size, "not a file");
        return -1;
    }
    if (fseek(file, 0, SEEK_END) != 0 || (length = ftell(file)) < 0 || fseek(file, 0, SEEK_SET) != 0) {
        fclose(file);
        snprintf(msg, size, "not a file");
        return -1;
    }
    if (length > MAX_FILE) {
        fclose(file);
        snprintf(msg, size, "file of %ld bytes is larger than the %ld accepted", length, MAX_FILE);
        return -1;
    }
    text = (char *)malloc((size_t)length + 1);  /* initialisation only: never on the step path */
    if (text == NULL) {
        fclose(file);
        snprintf(msg, size, "out of memory reading %ld bytes", length);
        return -1;
    }
    if (fread(text, 1, (size_t)length, file) != (size_t)length) {
        free(text);
        fclose(file);
        snprintf(msg, size, "read error");
        return -1;
    }
    fclose(file);
    text[length] = '\0';
    if (strlen(text) != (size_t)length) {
        free(text);
        snprintf(msg, size, "the file contains a NUL byte: not JSON text");
        return -1;
    }
    rc = rst_parse_json(text, d, msg, size);
    free(text);
    return rc;
}
